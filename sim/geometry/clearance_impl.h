// Template definitions of clearance.h, included only by clearance.cc (double) and
// clearance_jet.cc (the Jet types of the scalar list).
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "sim/geometry/clearance.h"

namespace sepsim::sim::internal {

template <typename T>
PosedPrimitive PoseValues(const Primitive& primitive, const BodyPose<T>& pose) {
  PosedPrimitive p;
  p.primitive = &primitive;
  p.R_WB = ValuesOf(pose.R_WB);
  p.p_WB = ValuesOf(pose.p_WB);
  return p;
}

// n·[(R_WB b*_B + p_WB) − (R_WA a*_A + p_WA)] − ρ_a − ρ_b at the fixed features of `r`
// (the envelope-theorem evaluation of clearance.h). For double: the solver's value.
template <typename T>
T PairDistance(const PosedPrimitive& a_val, const BodyPose<T>& pose_a,
               const PosedPrimitive& b_val, const BodyPose<T>& pose_b,
               const ConvexDistanceResult& r) {
  if constexpr (std::is_same_v<T, double>) {
    return r.distance;
  } else {
    const Vector3<double> a_A = a_val.R_WB.transpose() * (r.core_a_W - a_val.p_WB);
    const Vector3<double> b_B = b_val.R_WB.transpose() * (r.core_b_W - b_val.p_WB);
    const Vector3<T> a_W = pose_a.R_WB * a_A.template cast<T>() + pose_a.p_WB;
    const Vector3<T> b_W = pose_b.R_WB * b_B.template cast<T>() + pose_b.p_WB;
    return (b_W - a_W).dot(r.normal_W.template cast<T>()) -
           (a_val.primitive->core_radius + b_val.primitive->core_radius);
  }
}

// Lower bound on a pair's distance from bounding spheres [m].
inline double BoundingGap(const PosedPrimitive& a, const PosedPrimitive& b) {
  const Vector3<double> ca = a.R_WB * a.primitive->center_B + a.p_WB;
  const Vector3<double> cb = b.R_WB * b.primitive->center_B + b.p_WB;
  return (cb - ca).norm() - a.primitive->bounding_radius - b.primitive->bounding_radius;
}

}  // namespace sepsim::sim::internal

namespace sepsim::sim {

template <typename T>
Clearance<T> OutlineClearance(const Outline& a, const BodyPose<T>& pose_a, const Outline& b,
                              const BodyPose<T>& pose_b, const ClearanceOptions& options) {
  Clearance<T> out;
  if (a.empty() || b.empty()) return out;
  double best = std::numeric_limits<double>::infinity();
  ConvexDistanceResult best_result;
  PosedPrimitive best_a, best_b;
  for (size_t i = 0; i < a.primitives.size(); ++i) {
    const PosedPrimitive pa = internal::PoseValues(a.primitives[i], pose_a);
    for (size_t j = 0; j < b.primitives.size(); ++j) {
      const PosedPrimitive pb = internal::PoseValues(b.primitives[j], pose_b);
      if (options.bounding_sphere_culling && internal::BoundingGap(pa, pb) > best) continue;
      const ConvexDistanceResult r = ConvexSignedDistance(pa, pb, options.convex);
      out.converged = out.converged && r.converged;
      if (r.distance < best) {  // strict: ties keep the first pair
        best = r.distance;
        best_result = r;
        best_a = pa;
        best_b = pb;
        out.primitive_a = static_cast<int>(i);
        out.primitive_b = static_cast<int>(j);
      }
    }
  }
  if (out.primitive_a < 0) {
    // No pair had a distance to compare (a non-finite pose makes every one NaN): the
    // clearance is NaN, which the run reports as a non-finite value.
    out.distance = T(std::numeric_limits<double>::quiet_NaN());
    out.converged = false;
    return out;
  }
  out.distance = internal::PairDistance(best_a, pose_a, best_b, pose_b, best_result);
  out.normal_W = best_result.normal_W;
  out.point_a_W = best_result.core_a_W + best_a.primitive->core_radius * best_result.normal_W;
  out.point_b_W = best_result.core_b_W - best_b.primitive->core_radius * best_result.normal_W;
  return out;
}

template <typename T>
T SoftMinClearance(const Outline& a, const BodyPose<T>& pose_a, const Outline& b,
                   const BodyPose<T>& pose_b, double sharpness, const ClearanceOptions& options) {
  using std::exp;
  using std::log;
  if (a.empty() || b.empty()) return T(std::numeric_limits<double>::infinity());
  struct Pair {
    PosedPrimitive pa, pb;
    ConvexDistanceResult r;
  };
  std::vector<Pair> pairs;
  double c = std::numeric_limits<double>::infinity();
  for (const Primitive& pi : a.primitives) {
    for (const Primitive& pj : b.primitives) {
      Pair p{internal::PoseValues(pi, pose_a), internal::PoseValues(pj, pose_b), {}};
      p.r = ConvexSignedDistance(p.pa, p.pb, options.convex);
      c = std::min(c, p.r.distance);
      pairs.push_back(p);
    }
  }
  const double cutoff = c + 40.0 / sharpness;  // e^{−40}: below round-off of the sum
  T sum(0.0);
  for (const Pair& p : pairs) {
    if (p.r.distance > cutoff) continue;
    const T d = internal::PairDistance(p.pa, pose_a, p.pb, pose_b, p.r);
    sum += exp(-sharpness * (d - c));
  }
  return T(c) - log(sum) / sharpness;
}

template <typename T>
Clearance<T> PointClearance(const Vector3<double>& p_A, const BodyPose<T>& pose_a,
                            const Outline& b, const BodyPose<T>& pose_b) {
  Clearance<T> out;
  const Vector3<T> x_W = pose_a.R_WB * p_A.template cast<T>() + pose_a.p_WB;
  out.point_a_W = ValuesOf(x_W);
  if (b.empty()) return out;
  const Vector3<T> x_B = pose_b.R_WB.transpose() * (x_W - pose_b.p_WB);
  int active = -1;
  out.distance = SignedDistance(b, x_B, &active);
  out.primitive_b = active;
  const SurfacePoint s = ClosestSurfacePoint(b.primitives[active], ValuesOf(x_B));
  const Matrix3<double> R = ValuesOf(pose_b.R_WB);
  out.point_b_W = R * s.point_B + ValuesOf(pose_b.p_WB);
  out.normal_W = -(R * s.normal_B);
  return out;
}

}  // namespace sepsim::sim

#define SEPSIM_CLEARANCE_INSTANTIATE(T)                                                     \
  template Clearance<T> OutlineClearance<T>(const Outline&, const BodyPose<T>&,             \
                                            const Outline&, const BodyPose<T>&,             \
                                            const ClearanceOptions&);                       \
  template T SoftMinClearance<T>(const Outline&, const BodyPose<T>&, const Outline&,        \
                                 const BodyPose<T>&, double, const ClearanceOptions&);      \
  template Clearance<T> PointClearance<T>(const Vector3<double>&, const BodyPose<T>&,       \
                                          const Outline&, const BodyPose<T>&);
