#include "sim/geometry/primitive.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/core/default_scalars.h"
#include "sim/core/rotation.h"

namespace sepsim::sim {
namespace {

using Vec3 = Vector3<double>;

Vec3 ToVec(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }

// A unit vector perpendicular to the unit vector a.
Vec3 AnyPerpendicular(const Vec3& a) {
  const Vec3 other = std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return a.cross(other).normalized();
}

std::string Label(const PrimitiveProblem& p) {
  return p.name.empty() ? std::string("primitive") : "primitive '" + p.name + "'";
}

SurfacePoint CapsuleClosest(const Primitive& c, const Vec3& p) {
  const Vec3 u = c.p1_B - c.p0_B;
  const double uu = u.squaredNorm();
  const double t = uu > 0.0 ? std::clamp((p - c.p0_B).dot(u) / uu, 0.0, 1.0) : 0.0;
  const Vec3 q = c.p0_B + t * u;
  const Vec3 dq = p - q;
  const double rho = dq.norm();
  SurfacePoint s;
  // On the axis every radial direction is a closest direction; take one.
  s.normal_B = rho > 0.0 ? Vec3(dq / rho)
                         : (uu > 0.0 ? AnyPerpendicular(u.normalized()) : Vec3::UnitX());
  s.point_B = q + c.r0 * s.normal_B;
  s.distance = rho - c.r0;
  return s;
}

// Closest point of the segment a→b (2-D) to q; returns the squared distance.
double ClosestOnSegment2(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& q, Eigen::Vector2d* c) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  *c = a + t * ab;
  return (q - *c).squaredNorm();
}

SurfacePoint FrustumClosest(const Primitive& f, const Vec3& p) {
  const Vec3 axis_vec = f.p1_B - f.p0_B;
  const double length = axis_vec.norm();
  const Vec3 a = f.R_BP.col(0);
  const Vec3 d = p - f.p0_B;
  const double s = d.dot(a);
  // Radial part in the disc-plane basis: exactly ⊥ a even for points near the axis.
  const double d1 = d.dot(f.R_BP.col(1)), d2 = d.dot(f.R_BP.col(2));
  const double rho = std::hypot(d1, d2);
  const Vec3 e = rho > 0.0 ? Vec3((d1 * f.R_BP.col(1) + d2 * f.R_BP.col(2)) / rho)
                           : Vec3(f.R_BP.col(1));
  // Half-section trapezoid (s, ρ): cap s = 0, side, cap s = L, with outward normals.
  const Eigen::Vector2d q(s, rho);
  const Eigen::Vector2d v0(0.0, 0.0), v1(0.0, f.r0), v2(length, f.r1), v3(length, 0.0);
  const Eigen::Vector2d side_normal = Eigen::Vector2d(-(f.r1 - f.r0), length).normalized();
  const Eigen::Vector2d edge_normals[3] = {Eigen::Vector2d(-1.0, 0.0), side_normal,
                                           Eigen::Vector2d(1.0, 0.0)};
  const Eigen::Vector2d* ends[3][2] = {{&v0, &v1}, {&v1, &v2}, {&v2, &v3}};
  double best = std::numeric_limits<double>::infinity();
  int best_edge = 0;
  Eigen::Vector2d c2 = v0;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector2d ck;
    const double d2 = ClosestOnSegment2(*ends[k][0], *ends[k][1], q, &ck);
    if (d2 < best) {
      best = d2;
      best_edge = k;
      c2 = ck;
    }
  }
  const bool inside = s >= 0.0 && s <= length && rho <= f.r0 + (f.r1 - f.r0) * s / length;
  const double dist = std::sqrt(best);
  Eigen::Vector2d n2 = edge_normals[best_edge];
  if (dist > 1e-14 * (length + f.r0 + f.r1)) n2 = (inside ? -1.0 : 1.0) * (q - c2) / dist;
  SurfacePoint out;
  out.distance = inside ? -dist : dist;
  out.point_B = f.p0_B + c2.x() * a + c2.y() * e;
  out.normal_B = n2.x() * a + n2.y() * e;
  return out;
}

SurfacePoint BoxClosest(const Primitive& b, const Vec3& p_B) {
  const Vec3 x = b.R_BP.transpose() * (p_B - b.center_B);
  const Vec3 inner = (b.half.array() - b.r0).matrix();
  const Vec3 q = (x.cwiseAbs() - inner);
  SurfacePoint out;
  Vec3 c_inner, n_local;
  if ((q.array() > 0.0).any()) {
    c_inner = x.cwiseMax(-inner).cwiseMin(inner);
    const Vec3 dx = x - c_inner;
    const double r = dx.norm();
    n_local = dx / r;
    out.distance = r - b.r0;
  } else {
    int i = 0;
    q.maxCoeff(&i);  // the nearest face
    n_local = Vec3::Zero();
    n_local[i] = x[i] >= 0.0 ? 1.0 : -1.0;
    c_inner = x;
    c_inner[i] = n_local[i] * inner[i];
    out.distance = q[i] - b.r0;
  }
  out.point_B = b.center_B + b.R_BP * (c_inner + b.r0 * n_local);
  out.normal_B = b.R_BP * n_local;
  return out;
}

SurfacePoint EllipsoidClosest(const Primitive& el, const Vec3& p_B) {
  const Vec3 y = el.R_BP.transpose() * (p_B - el.center_B);
  const double scale = el.half.maxCoeff();
  const Vec3 e = el.half / scale;  // semi-axes, largest = 1
  const Vec3 z = y.cwiseAbs() / scale;
  const Vec3 e2 = e.cwiseProduct(e);
  const double m = e2.minCoeff();
  // F(t) = Σ (e_i z_i/(t + e_i²))² − 1 and F'(t); terms with z_i = 0 vanish identically.
  auto eval = [&](double t, double* df) {
    double f = -1.0, g = 0.0;
    for (int i = 0; i < 3; ++i) {
      if (z[i] == 0.0) continue;
      const double r = e[i] * z[i] / (t + e2[i]);
      f += r * r;
      g += -2.0 * r * r / (t + e2[i]);
    }
    *df = g;
    return f;
  };
  bool unbounded_at_lo = false;  // some smallest axis has z ≠ 0: F → +∞ at t → −m
  for (int i = 0; i < 3; ++i)
    if (e2[i] == m && z[i] > 0.0) unbounded_at_lo = true;
  double dummy = 0.0;
  Vec3 x = Vec3::Zero();  // closest point, first octant, scaled
  double t = 0.0;
  if (!unbounded_at_lo && eval(-m, &dummy) < 0.0) {
    // Eberly's degenerate case: the closest point leaves the plane z_k = 0.
    t = -m;
    int k = -1;
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) {
      if (e2[i] == m) {
        if (k < 0) k = i;
        continue;
      }
      x[i] = e2[i] * z[i] / (e2[i] - m);
      sum += (x[i] / e[i]) * (x[i] / e[i]);
    }
    x[k] = e[k] * std::sqrt(std::max(0.0, 1.0 - sum));
  } else {
    double lo = -m;
    double hi = std::max(z.norm() - m, -m);  // F(hi) ≤ 0 since e_max = 1
    t = hi;
    for (int iter = 0; iter < 64; ++iter) {
      double df = 0.0;
      const double f = eval(t, &df);
      if (f == 0.0) break;
      if (f > 0.0) lo = t; else hi = t;
      double next = df < 0.0 ? t - f / df : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = std::abs(next - t) <= 4.0 * std::numeric_limits<double>::epsilon() *
                                                   std::max(std::abs(t), m);
      t = next;
      if (done || hi - lo <= 0.0) break;
    }
    for (int i = 0; i < 3; ++i) x[i] = z[i] == 0.0 ? 0.0 : e2[i] * z[i] / (t + e2[i]);
  }
  // Back to the signs of y and to metres.
  Vec3 c_local, n_local;
  for (int i = 0; i < 3; ++i) {
    const double sign = y[i] < 0.0 ? -1.0 : 1.0;
    c_local[i] = sign * x[i] * scale;
    n_local[i] = c_local[i] / (el.half[i] * el.half[i]);  // gradient of Σ(x_i/e_i)²
  }
  n_local.normalize();
  const double level = (y.cwiseQuotient(el.half)).squaredNorm();
  const double dist = (y - c_local).norm();
  SurfacePoint out;
  out.distance = level < 1.0 ? -dist : dist;
  out.point_B = el.center_B + el.R_BP * c_local;
  out.normal_B = el.R_BP * n_local;
  return out;
}

}  // namespace

Primitive CompilePrimitive(const PrimitiveProblem& problem) {
  using Kind = PrimitiveProblem::Kind;
  Primitive p;
  p.kind = problem.kind;
  p.name = problem.name;
  p.R_BP = RotationFromEuler321(problem.euler[0], problem.euler[1], problem.euler[2]);
  const std::string label = Label(problem);
  switch (problem.kind) {
    case Kind::kCapsule: {
      if (!(problem.radius >= 0.0)) throw std::invalid_argument(label + ": radius < 0");
      p.p0_B = ToVec(problem.end0_B);
      p.p1_B = ToVec(problem.end1_B);
      p.r0 = p.r1 = problem.radius;
      p.core_radius = problem.radius;
      p.center_B = 0.5 * (p.p0_B + p.p1_B);
      p.bounding_radius = 0.5 * (p.p1_B - p.p0_B).norm() + problem.radius;
      break;
    }
    case Kind::kFrustum: {
      p.p0_B = ToVec(problem.end0_B);
      p.p1_B = ToVec(problem.end1_B);
      if (!((p.p1_B - p.p0_B).norm() > 0.0))
        throw std::invalid_argument(label + ": frustum axis has zero length");
      if (!(problem.radius0 >= 0.0 && problem.radius1 >= 0.0))
        throw std::invalid_argument(label + ": frustum radius < 0");
      p.r0 = problem.radius0;
      p.r1 = problem.radius1;
      {  // R_BP = [a, e1, e2]: the axis and a basis of the disc planes (euler is unused)
        const Vec3 a = (p.p1_B - p.p0_B).normalized();
        const Vec3 e1 = AnyPerpendicular(a);
        p.R_BP.col(0) = a;
        p.R_BP.col(1) = e1;
        p.R_BP.col(2) = a.cross(e1);
      }
      p.center_B = 0.5 * (p.p0_B + p.p1_B);
      const double half_length = 0.5 * (p.p1_B - p.p0_B).norm();
      p.bounding_radius = std::hypot(half_length, std::max(p.r0, p.r1));
      break;
    }
    case Kind::kEllipsoid: {
      p.center_B = ToVec(problem.center_B);
      p.half = ToVec(problem.half_extents);
      if (!(p.half.minCoeff() > 0.0))
        throw std::invalid_argument(label + ": ellipsoid semi-axes must be > 0");
      p.bounding_radius = p.half.maxCoeff();
      break;
    }
    case Kind::kBox: {
      p.center_B = ToVec(problem.center_B);
      p.half = ToVec(problem.half_extents);
      p.r0 = p.r1 = problem.radius;
      p.core_radius = problem.radius;
      if (!(p.half.minCoeff() >= 0.0) || !(problem.radius >= 0.0) ||
          problem.radius > p.half.minCoeff())
        throw std::invalid_argument(label + ": box needs 0 ≤ rounding radius ≤ half-extents");
      p.bounding_radius = p.half.norm();
      break;
    }
  }
  return p;
}

Outline CompileOutline(const OutlineProblem& problem) {
  Outline outline;
  for (const PrimitiveProblem& p : problem.primitives)
    outline.primitives.push_back(CompilePrimitive(p));
  return outline;
}

SurfacePoint ClosestSurfacePoint(const Primitive& primitive, const Vector3<double>& p_B) {
  switch (primitive.kind) {
    case Primitive::Kind::kCapsule: return CapsuleClosest(primitive, p_B);
    case Primitive::Kind::kFrustum: return FrustumClosest(primitive, p_B);
    case Primitive::Kind::kBox: return BoxClosest(primitive, p_B);
    case Primitive::Kind::kEllipsoid: return EllipsoidClosest(primitive, p_B);
  }
  return {};
}

Vector3<double> SupportCore(const Primitive& primitive, const Vector3<double>& u_B) {
  switch (primitive.kind) {
    case Primitive::Kind::kCapsule:
      return u_B.dot(primitive.p1_B - primitive.p0_B) > 0.0 ? primitive.p1_B : primitive.p0_B;
    case Primitive::Kind::kFrustum: {
      // Radial direction from the disc-plane basis (R_BP columns 1, 2), so that w ⊥ a to
      // round-off even when u is almost along the axis (u − (u·a)a would be noise).
      const double u1 = u_B.dot(primitive.R_BP.col(1)), u2 = u_B.dot(primitive.R_BP.col(2));
      const double n = std::hypot(u1, u2);
      const Vec3 w = n > 0.0 ? Vec3((u1 * primitive.R_BP.col(1) + u2 * primitive.R_BP.col(2)) / n)
                             : Vec3::Zero();
      const Vec3 s0 = primitive.p0_B + primitive.r0 * w;
      const Vec3 s1 = primitive.p1_B + primitive.r1 * w;
      return u_B.dot(s1) > u_B.dot(s0) ? s1 : s0;
    }
    case Primitive::Kind::kEllipsoid: {
      const Vec3 u = primitive.R_BP.transpose() * u_B;
      const Vec3 eu = primitive.half.cwiseProduct(u);
      const double n = eu.norm();
      if (!(n > 0.0)) return primitive.center_B;
      return primitive.center_B + primitive.R_BP * (primitive.half.cwiseProduct(eu) / n);
    }
    case Primitive::Kind::kBox: {
      const Vec3 u = primitive.R_BP.transpose() * u_B;
      Vec3 x;
      for (int i = 0; i < 3; ++i)
        x[i] = (u[i] >= 0.0 ? 1.0 : -1.0) * (primitive.half[i] - primitive.r0);
      return primitive.center_B + primitive.R_BP * x;
    }
  }
  return primitive.center_B;
}

template <typename T>
T SignedDistance(const Primitive& primitive, const Vector3<T>& p_B) {
  const SurfacePoint s = ClosestSurfacePoint(primitive, ValuesOf(p_B));
  if constexpr (std::is_same_v<T, double>) {
    return s.distance;
  } else {
    // Envelope theorem: value and first derivative of d at fixed (c, n).
    return (p_B - s.point_B.template cast<T>()).dot(s.normal_B.template cast<T>());
  }
}

template <typename T>
T SignedDistance(const Outline& outline, const Vector3<T>& p_B, int* active) {
  T best(std::numeric_limits<double>::infinity());
  int best_index = -1;
  for (size_t i = 0; i < outline.primitives.size(); ++i) {
    const T d = SignedDistance(outline.primitives[i], p_B);
    if (best_index < 0 || ValueOf(d) < ValueOf(best)) {
      best = d;
      best_index = static_cast<int>(i);
    }
  }
  if (active != nullptr) *active = best_index;
  return best;
}

#define SEPSIM_PRIMITIVE_INSTANTIATE(T)                                    \
  template T SignedDistance<T>(const Primitive&, const Vector3<T>&); \
  template T SignedDistance<T>(const Outline&, const Vector3<T>&, int*);

SEPSIM_FOR_EACH_SCALAR(SEPSIM_PRIMITIVE_INSTANTIATE)
#undef SEPSIM_PRIMITIVE_INSTANTIATE

}  // namespace sepsim::sim
