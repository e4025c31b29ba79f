// Signed distance between two posed convex primitives, on values (double): GJK for
// separated cores, EPA when the cores overlap.
//
// Each primitive is core ⊕ ball(ρ) (primitive.h): capsule = segment ⊕ ball(r), rounded
// box = inner box ⊕ ball(ρ), frustum and ellipsoid with ρ = 0. The signed distance is
//   sd(A, B) = sd(core_A, core_B) − ρ_A − ρ_B,
// exact for separated cores and for overlap up to ρ_A + ρ_B (so capsule–capsule and
// sphere–anything penetration is as exact as separation). With the Minkowski difference
// M = core_A − core_B and its support h_M(u) = h_A(u) + h_B(−u),
//   sd(core_A, core_B) = −min_{|u|=1} h_M(u) = max_{|u|=1} [min_{b∈B} u·b − max_{a∈A} u·a],
// which is the distance when 0 ∉ M and minus the penetration depth when 0 ∈ M. The
// maximising u is the unit normal n from A to B, attained at a* ∈ A, b* ∈ B with
//   sd(core_A, core_B) = n·(b* − a*).
//
// Method and why. GJK (E. G. Gilbert, D. W. Johnson, S. S. Keerthi, IEEE J. Robotics and
// Automation 4(2), 1988; the sub-algorithm as in C. Ericson, "Real-Time Collision
// Detection", 2005, §5.1.5 and §9.5) needs only the support mappings, which are one line
// per primitive, and gives a certified bracket |v| − v·w/|v| ≤ gap on the distance at
// every iteration, so its stopping test is value-based and its error is known (distance
// tolerance below). A closest-point iteration with the point SDFs would need two
// projections per step and converges linearly on flat faces. For overlapping cores (deep
// penetration only) the expanding polytope algorithm (G. van den Bergen, "Proximity
// queries and penetration depth computation on 3D game objects", GDC 2001) refines a
// polytope inside M towards the face nearest the origin; on curved cores it converges
// like a tessellation, hence its looser tolerance.
//
// The result carries n, a*, b* (the features); clearance.h re-evaluates n·(b* − a*) with
// Jet-valued poses at these fixed points (envelope theorem).
#pragma once

#include "sim/core/eigen_types.h"
#include "sim/geometry/primitive.h"

namespace sepsim::sim {

/// A primitive placed in the common frame W: x_W = R_WB x_B + p_WB.
struct PosedPrimitive {
  const Primitive* primitive = nullptr;
  Matrix3<double> R_WB = Matrix3<double>::Identity();
  Vector3<double> p_WB = Vector3<double>::Zero();  ///< [m] body origin in W
};

struct ConvexDistanceOptions {
  /// [m] GJK stops when the certified gap on the distance is below
  /// max(distance_tolerance, 1e-13 × size), size = sum of bounding radii. When round-off
  /// stalls it first (near-touching cores), converged means gap ≤ max(tol, 1e-7 × size).
  double distance_tolerance = 1e-10;
  /// [-] EPA stops when the support in the nearest face's normal is within this fraction
  /// of `size` of the face (the penetration depth's error bound).
  double penetration_tolerance = 1e-7;
  int max_gjk_iterations = 128;
  int max_epa_iterations = 256;
};

struct ConvexDistanceResult {
  double distance = 0.0;  ///< [m] signed distance of the primitives (cores less ρ_A + ρ_B)
  double core_distance = 0.0;                         ///< [m] n·(b* − a*)
  Vector3<double> normal_W = Vector3<double>::UnitX();  ///< [-] unit, from A to B
  Vector3<double> core_a_W = Vector3<double>::Zero();   ///< [m] a* on core A, W
  Vector3<double> core_b_W = Vector3<double>::Zero();   ///< [m] b* on core B, W
  /// [m] GJK's certified bracket on core_distance when it stopped (|v| − v·w/|v|): the
  /// exact distance lies in [core_distance − gap, core_distance]. 0 after EPA.
  double gap = 0.0;
  bool penetrating_cores = false;  ///< EPA was used
  bool converged = false;          ///< stopping test met (else the iteration cap)
  int iterations = 0;              ///< GJK + EPA iterations
};

/// Signed distance between two posed convex primitives (file comment).
ConvexDistanceResult ConvexSignedDistance(const PosedPrimitive& a, const PosedPrimitive& b,
                                          const ConvexDistanceOptions& options = {});

}  // namespace sepsim::sim
