// Clearance between posed bodies: outline–outline, named point–outline, outline–plume,
// and a smooth soft-min for optimizers.
//
// Model. Outline O_A = ∪_i P_i fixed in body A, placed in the common frame W by
// x_W = R_WA x_A + p_WA (likewise B). The clearance is
//   c(A, B) = min_{i,j} sd(P_i, Q_j)                                   (1)
// with sd the signed distance of two convex primitives (convex_distance.h). When the
// outlines are apart (1) is their exact distance; when they intersect it is negative
// (some pair intersects iff the unions do) and −c is a lower bound on the penetration
// depth of the unions. The clearance of a point x fixed in A is sd(R_WB^T(x_W − p_WB), O_B)
// (primitive.h). A plume is a frustum outline fixed in the firing body (PlumeOutline).
//
// Derivatives. A Jet pass first solves (1) on the values, giving the active pair (i, j),
// its unit normal n (W, from A to B) and the closest core points a*, b*, then returns
//   c = n·[(R_WB b*_B + p_WB) − (R_WA a*_A + p_WA)] − ρ_i − ρ_j
// with n, a*_A, b*_B held fixed and the poses Jet-valued. The value is that of (1); the
// first derivative is exact wherever (1) is differentiable, by the envelope theorem: sd
// is a max–min over (u, a, b) of u·(b − a), and at a saddle point the derivative of the
// optimisers drops out. Where the active pair changes (two pairs at equal distance) c is
// only continuous; we take the derivative of the pair that is minimal by value (ties:
// the first in primitive order), which is finite and one of the one-sided derivatives.
//
// Soft-min (for optimizers, which need a C¹ objective across such switches):
//   c_k = −(1/k) log Σ_{i,j} exp(−k sd_ij),   c − log(N)/k ≤ c_k ≤ c,            (2)
// N the number of pairs (the exact bound; pairs with sd_ij > c + 40/k are dropped,
// changing c_k by less than N e^{−40}/k). (2) is evaluated shifted by the value of c so
// it never overflows.
#pragma once

#include <limits>
#include <string>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/geometry/convex_distance.h"
#include "sim/geometry/outline.h"
#include "sim/geometry/primitive.h"

namespace sepsim::sim {

/// Pose of a body in the common frame W: x_W = R_WB x_B + p_WB.
template <typename T>
struct BodyPose {
  Matrix3<T> R_WB = Matrix3<T>::Identity();  ///< rotation body → W
  Vector3<T> p_WB = Vector3<T>::Zero();      ///< [m] body origin (CG) in W
};

/// Clearance and its witnesses. Witness points and normal are values (double).
template <typename T>
struct Clearance {
  T distance = T(std::numeric_limits<double>::infinity());  ///< [m] signed, < 0 overlap
  int primitive_a = -1;  ///< active primitive of A (−1: A is a point, or an outline empty)
  int primitive_b = -1;  ///< active primitive of B
  Vector3<double> point_a_W = Vector3<double>::Zero();  ///< [m] witness on A's surface
  Vector3<double> point_b_W = Vector3<double>::Zero();  ///< [m] witness on B's surface
  Vector3<double> normal_W = Vector3<double>::UnitX();  ///< [-] unit, from A to B
  bool converged = true;  ///< every convex query met its stopping test
};

struct ClearanceOptions {
  ConvexDistanceOptions convex;
  /// Skip a primitive pair whose bounding spheres are farther apart than the best
  /// distance so far (exact: such a pair cannot be the minimum).
  bool bounding_sphere_culling = true;
};

/// Clearance (1) between two posed outlines [m]. Empty outline: +infinity.
/// @tparam T double or Jet8 (Jet: derivative w.r.t. the poses, file comment)
template <typename T>
Clearance<T> OutlineClearance(const Outline& a, const BodyPose<T>& pose_a, const Outline& b,
                              const BodyPose<T>& pose_b, const ClearanceOptions& options = {});

/// Soft-min clearance (2) [m] with sharpness k [1/m] > 0; c − log(N)/k ≤ c_k ≤ c.
/// Empty outline: +infinity.
template <typename T>
T SoftMinClearance(const Outline& a, const BodyPose<T>& pose_a, const Outline& b,
                   const BodyPose<T>& pose_b, double sharpness,
                   const ClearanceOptions& options = {});

/// Clearance [m] of the point p_A (body A axes, [m]) to B's outline: signed distance,
/// negative inside. point_a_W is the point itself, primitive_a = −1.
template <typename T>
Clearance<T> PointClearance(const Vector3<double>& p_A, const BodyPose<T>& pose_a,
                            const Outline& b, const BodyPose<T>& pose_b);

/// The plume boundary as a one-frustum outline in the firing body's axes: from the exit
/// (radius r_e) along the normalised flow direction over `length`, far radius
/// r_e + length tan(half_angle). Throws std::invalid_argument on a bad plume.
Outline PlumeOutline(const PlumeProblem& plume);

}  // namespace sepsim::sim
