// Convex primitives of a body outline: signed distance of a point, closest surface point,
// and the support mapping used by the pair distance (convex_distance.h).
//
// Signed distance (negative inside) of a point p to each primitive, all exact:
//   capsule    d = |p − q| − r,  q = p0 + clamp(((p − p0)·u)/|u|², 0, 1) u,  u = p1 − p0.
//   frustum    the 2-D problem in (axial s, radial ρ) coordinates: distance to the three
//              edges of the half-section trapezoid (cap s = 0, side, cap s = L), signed by
//              the inside test 0 ≤ s ≤ L, ρ ≤ r0 + (r1 − r0) s/L. (The axis ρ = 0 is not a
//              boundary, so it is not an edge.)
//   box        q = |x| − (h − ρ) in the box axes; d = |max(q, 0)| + min(max_i q_i, 0) − ρ.
//   ellipsoid  not closed-form. Closest point x_i = e_i² y_i/(t + e_i²) of y (box axes),
//              with t the root of F(t) = Σ (e_i y_i/(t + e_i²))² − 1 on t > −min e_i²,
//              where F is strictly decreasing and convex (D. Eberly, "Distance from a
//              Point to an Ellipse, an Ellipsoid, or a Hyperellipsoid", Geometric Tools,
//              2013, §3). Exact iterative method: Newton's method safeguarded by bisection
//              on the bracket [−min e², e_max |y| − min e²], at most 64 iterations,
//              stopping when the step is below 2 ulp of t (value-based). Degenerate case
//              (y = 0 on every smallest axis, inside near the centre plane): t = −min e²
//              and the closest point leaves that plane (Eberly's special case).
//              Accuracy: t to a few ulp, so the distance to ~1e-15 of the semi-axes; the
//              test against a brute-force sampled closest point agrees to its sampling
//              error (primitive_test.cc).
// Inside a union of primitives min_i d_i has the right sign everywhere and is exact
// outside; inside, it is an upper bound (|min d_i| ≤ true depth), see SignedDistance.
//
// Derivatives (T = Jet): every SignedDistance finds the closest surface point c and the
// outward normal n on the values, then returns d = n·(p − c) with c and n fixed. This has
// the exact value and the exact first derivative ∂d/∂p = n (the envelope theorem:
// d(p) = ±min_c |p − c|, the derivative of the minimiser drops out), and it stays finite
// on the surface and on a capsule's axis, where the closed forms above are singular
// (there n is one of the subgradients).
//
// Support mapping of the primitive's *core* (the primitive less its radius ρ_core):
// capsule → segment (ρ_core = r), rounded box → inner box (ρ_core = ρ), frustum and
// ellipsoid → themselves (ρ_core = 0). s(u) = argmax_{x ∈ core} u·x:
//   segment  p0 or p1;   inner box  c + R (sign(R^T u) ∘ (h − ρ));
//   frustum  the better of the two rims c_k + r_k w, w = unit(u − (u·a) a);
//   ellipsoid c + R E² R^T u / |E R^T u|, E = diag(e).
#pragma once

#include <string>
#include <vector>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/geometry/outline.h"

namespace sepsim::sim {

/// A primitive in body coordinates, ready for evaluation (built by CompilePrimitive).
struct Primitive {
  using Kind = PrimitiveProblem::Kind;
  Kind kind = Kind::kCapsule;
  std::string name;
  Vector3<double> p0_B = Vector3<double>::Zero();  ///< [m] capsule/frustum axis end p0
  Vector3<double> p1_B = Vector3<double>::Zero();  ///< [m] capsule/frustum axis end p1
  double r0 = 0.0;  ///< [m] capsule radius; frustum radius at p0; box rounding radius ρ
  double r1 = 0.0;  ///< [m] frustum radius at p1 (capsule: = r0)
  Vector3<double> center_B = Vector3<double>::Zero();  ///< [m] centre (all kinds)
  /// Primitive axes in body axes (ellipsoid, box); frustum: [axis, e1, e2] with e1, e2 a
  /// basis of the disc planes.
  Matrix3<double> R_BP = Matrix3<double>::Identity();
  Vector3<double> half = Vector3<double>::Zero();  ///< [m] semi-axes e / outer half-extents h
  double core_radius = 0.0;      ///< [m] ρ_core: primitive = core ⊕ ball(ρ_core)
  double bounding_radius = 0.0;  ///< [m] the primitive lies in the ball(center_B, this)
};

/// A compiled outline: the union of its primitives, in body coordinates.
struct Outline {
  std::vector<Primitive> primitives;
  bool empty() const { return primitives.empty(); }
};

/// Validates and compiles one primitive. Throws std::invalid_argument with the
/// primitive's name on negative or inconsistent sizes (e.g. box rounding > min h,
/// zero-length frustum, non-positive semi-axis).
Primitive CompilePrimitive(const PrimitiveProblem& problem);
/// Compiles every primitive of an outline (see CompilePrimitive).
Outline CompileOutline(const OutlineProblem& problem);

/// Closest point of a primitive's surface to a query point, with the outward normal.
struct SurfacePoint {
  double distance = 0.0;                                  ///< [m] signed, < 0 inside
  Vector3<double> point_B = Vector3<double>::Zero();      ///< [m] closest surface point
  Vector3<double> normal_B = Vector3<double>::UnitX();    ///< [-] outward unit normal there
};

/// Closest surface point of `primitive` to p_B [m] (body axes, dim 3), with the signed
/// distance. Exact for capsule, frustum and box; ellipsoid: see the file comment.
SurfacePoint ClosestSurfacePoint(const Primitive& primitive, const Vector3<double>& p_B);

/// Support point s(u) [m] of the primitive's core (body axes) in the direction u_B
/// (body axes, any length; u = 0 returns the centre).
Vector3<double> SupportCore(const Primitive& primitive, const Vector3<double>& u_B);

/// Signed distance [m] of p_B [m] (body axes, dim 3) to the primitive, negative inside.
/// For Jets: value and first derivative exact, finite everywhere (file comment).
/// @tparam T double or Jet8
template <typename T>
T SignedDistance(const Primitive& primitive, const Vector3<T>& p_B);

/// Signed distance [m] of p_B to the union: min_i d_i by value (the derivative is that of
/// the active primitive, whose index goes to *active if given). Exact outside the union;
/// inside, an upper bound on the true signed distance with the right sign. An empty
/// outline returns +infinity (value) and *active = −1.
template <typename T>
T SignedDistance(const Outline& outline, const Vector3<T>& p_B, int* active = nullptr);

}  // namespace sepsim::sim
