#include "sim/geometry/impingement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/default_scalars.h"

namespace sepsim::sim {

namespace {

template <typename T>
Vector3<T> Unit(const Vector3<T>& v) {
  using std::sqrt;
  return v / sqrt(v.squaredNorm());
}

// Entry parameter t ≥ 0 of the ray o + t u (|u| = 1) into the sphere (c, r); +inf if it
// misses; 0 if o is inside.
double SphereEntry(const Vector3<double>& o, const Vector3<double>& u, const Vector3<double>& c,
                   double r) {
  const Vector3<double> oc = o - c;
  const double b = oc.dot(u);
  const double cc = oc.squaredNorm() - r * r;
  if (cc <= 0.0) return 0.0;
  const double disc = b * b - cc;
  if (disc < 0.0 || b > 0.0) return std::numeric_limits<double>::infinity();
  return -b - std::sqrt(disc);
}

}  // namespace

template <typename T>
Vector3<T> SurfaceNormal(const Primitive& p, const Vector3<T>& x, const Vector3<double>& n_value) {
  using Kind = Primitive::Kind;
  switch (p.kind) {
    case Kind::kCapsule: {
      const Vector3<double> u = p.p1_B - p.p0_B;
      const double uu = u.squaredNorm();
      Vector3<T> q = p.p0_B.template cast<T>();
      if (uu > 0.0) {
        const T t = (x - p.p0_B.template cast<T>()).dot(u.template cast<T>()) / uu;
        if (ValueOf(t) >= 1.0) q = p.p1_B.template cast<T>();
        else if (ValueOf(t) > 0.0) q += t * u.template cast<T>();
      }
      return Unit(Vector3<T>(x - q));
    }
    case Kind::kFrustum: {
      const Vector3<double> a = p.R_BP.col(0);
      if (std::abs(n_value.dot(a)) > 1.0 - 1e-9) return n_value.template cast<T>();  // a cap
      const Vector3<T> d = x - p.p0_B.template cast<T>();
      const Vector3<T> w = d - a.template cast<T>() * d.dot(a.template cast<T>());
      const double length = (p.p1_B - p.p0_B).norm();
      const double k = std::hypot(length, p.r1 - p.r0);
      return Vector3<T>((length / k) * Unit(w) - ((p.r1 - p.r0) / k) * a.template cast<T>());
    }
    case Kind::kBox: {
      if (!(p.r0 > 0.0)) return n_value.template cast<T>();
      const Vector3<T> y = p.R_BP.transpose().template cast<T>() * (x - p.center_B.template cast<T>());
      Vector3<T> c = y;
      for (int i = 0; i < 3; ++i) {
        const double inner = p.half[i] - p.r0;
        if (ValueOf(y[i]) > inner) c[i] = T(inner);
        if (ValueOf(y[i]) < -inner) c[i] = T(-inner);
      }
      const Vector3<T> dy = y - c;
      if (!(ValueOf(dy.squaredNorm()) > 0.0)) return n_value.template cast<T>();
      return p.R_BP.template cast<T>() * Unit(dy);
    }
    case Kind::kEllipsoid: {
      Vector3<T> y = p.R_BP.transpose().template cast<T>() * (x - p.center_B.template cast<T>());
      for (int i = 0; i < 3; ++i) y[i] /= p.half[i] * p.half[i];
      return p.R_BP.template cast<T>() * Unit(y);
    }
  }
  return n_value.template cast<T>();
}

template <typename T>
ImpingementLoads<T> PlumeImpingement(const PlumeShape<T>& plume, const BodyPose<T>& pose_firing,
                                     const T& momentum_flux, const Outline& target,
                                     const BodyPose<T>& pose_target,
                                     const ImpingementOptions& options) {
  ImpingementLoads<T> out;
  if (target.empty() || !(ValueOf(momentum_flux) > 0.0)) return out;
  const int n_rays = std::max(1, options.rings) * std::max(1, options.sectors);
  const T flux_per_ray = momentum_flux / static_cast<double>(n_rays);
  // The plume's axes in the firing body: d and a basis e1, e2 of the exit plane, chosen on
  // the values (the helper axis) and T-valued (they turn with d).
  const Vector3<T> d = Unit(plume.direction_B);
  const Vector3<double> dv = ValuesOf(d);
  int helper = 0;
  dv.cwiseAbs().minCoeff(&helper);
  const Vector3<T> e1 = Unit(Vector3<T>(Vector3<T>::Unit(helper).cross(d)));
  const Vector3<T> e2 = d.cross(e1);
  using std::tan;
  const T tan_theta = tan(plume.half_angle);
  // Firing body axes → target body axes.
  const Matrix3<T> R_TF = pose_target.R_WB.transpose() * pose_firing.R_WB;
  const Vector3<T> p_TF = pose_target.R_WB.transpose() * (pose_firing.p_WB - pose_target.p_WB);
  for (int i = 0; i < std::max(1, options.rings); ++i) {
    const double a = std::sqrt((i + 0.5) / std::max(1, options.rings));
    for (int j = 0; j < std::max(1, options.sectors); ++j) {
      const double phi = 2.0 * M_PI * (j + 0.5) / std::max(1, options.sectors);
      const Vector3<T> radial = std::cos(phi) * e1 + std::sin(phi) * e2;
      const Vector3<T> o_F = plume.exit_B + (a * plume.exit_radius) * radial;
      const Vector3<T> u_F = Unit(Vector3<T>(d + (a * tan_theta) * radial));
      const Vector3<T> o = R_TF * o_F + p_TF;  // target axes
      const Vector3<T> u = R_TF * u_F;
      const Vector3<double> ov = ValuesOf(o), uv = ValuesOf(u);
      // The ray ends where it leaves the plume's length: s = t (u·d) = L.
      const double cos_ray = ValueOf(u_F.dot(d));
      const double t_end = cos_ray > 0.0 ? plume.length / cos_ray : 0.0;
      double t = std::numeric_limits<double>::infinity();
      for (const Primitive& prim : target.primitives)
        t = std::min(t, SphereEntry(ov, uv, prim.center_B, prim.bounding_radius));
      if (!(t < t_end)) continue;
      int active = -1;
      bool hit = false;
      if (SignedDistance(target, ov, &active) <= 0.0) continue;  // starts inside: no flow
      for (int step = 0; step < options.max_steps && t < t_end; ++step) {
        const double sd = SignedDistance(target, Vector3<double>(ov + t * uv), &active);
        if (sd < options.hit_tolerance) {
          hit = true;
          break;
        }
        t += sd;
      }
      if (!hit || !(t < t_end) || active < 0) continue;
      const Primitive& prim = target.primitives[active];
      // One Newton step on the tangent plane makes the hit exact to O(tolerance²·curvature),
      // so the load does not jitter with the number of tracing steps.
      SurfacePoint sp = ClosestSurfacePoint(prim, Vector3<double>(ov + t * uv));
      if (std::abs(sp.normal_B.dot(uv)) > 1e-12) {
        const double t1 = sp.normal_B.dot(sp.point_B - ov) / sp.normal_B.dot(uv);
        sp = ClosestSurfacePoint(prim, Vector3<double>(ov + t1 * uv));
      }
      if (!(sp.normal_B.dot(uv) < 0.0)) continue;  // grazing the silhouette
      const Vector3<T> n0 = sp.normal_B.template cast<T>();
      const T t_T = n0.dot(Vector3<T>(sp.point_B.template cast<T>() - o)) / n0.dot(u);
      const Vector3<T> x = o + t_T * u;
      const Vector3<T> n = SurfaceNormal(prim, x, sp.normal_B);
      const Vector3<T> f = (flux_per_ray * u.dot(n)) * n;
      out.F_B += f;
      out.M_B += x.cross(f);
      ++out.rays_hit;
    }
  }
  return out;
}

#define SEPSIM_INSTANTIATE_IMPINGEMENT(T)                                                 \
  template Vector3<T> SurfaceNormal(const Primitive&, const Vector3<T>&,                  \
                                    const Vector3<double>&);                              \
  template ImpingementLoads<T> PlumeImpingement(const PlumeShape<T>&, const BodyPose<T>&, \
                                                const T&, const Outline&,                 \
                                                const BodyPose<T>&, const ImpingementOptions&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_IMPINGEMENT)
#undef SEPSIM_INSTANTIATE_IMPINGEMENT

}  // namespace sepsim::sim
