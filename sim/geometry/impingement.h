// Force and moment of a plume impinging on another body's outline: a momentum-flux
// (Newtonian) model on rays.
//
// Model. The jet carries the axial momentum flux J [N] — its engine's thrust: once the
// exhaust has expanded to the ambient pressure, the momentum balance of the free jet makes
// its momentum flux equal to the thrust F = ṁ v_e + (p_e − p_a) A_e (= ṁ v_e for a jet
// exhausting at ambient pressure). J is spread uniformly over the plume's cross-section
// (the cone of plume.h: radius r(s) = r_e + s tan θ at the distance s from the exit), so
// the momentum flux per unit area q(s) = J / (π r(s)²) decays as the plume widens, and is
// zero outside the boundary and beyond the plume's length. We carry it on N = rings ×
// sectors rays: ray k leaves the exit disc at the centre of an equal-area cell (fraction
// a_k = √((i + ½)/rings) of the exit radius, azimuth φ = 2π (j + ½)/sectors) in the
// direction d + a_k tan θ (cos φ e1 + sin φ e2), so it stays at the fraction a_k of the
// local radius and every ray tube carries J/N at every s. A ray gives up its momentum
// normal to the surface where it first meets the outline (outward unit normal n, ray
// direction u, u·n < 0) and keeps the tangential part (Newtonian impact, no rebound):
//   F_k = (J/N) (u·n) n,   M_k = x_k × F_k   (about the body's origin, the CG)          (1)
// equivalent to the pressure q (u·n)² on the surface's area, i.e. q |u·n| on its area
// projected normal to the jet. Hand cases: a flat plate normal to a uniform (θ = 0) jet and
// larger than it takes F = J = ṁ v_e; a plate inclined by χ, J cos χ along its normal; a
// plate normal to a diverging cone, J · 2 (sec θ − 1)/tan² θ (the area mean of cos β over
// the cross-section, tan β = a tan θ). Shadowing by the body itself is exact (first hit
// along each ray); another body between the nozzle and this one is not seen.
// Range of validity: continuum, the plume's far field (downstream of the first shock
// cell), a surface that turns the flow without reflecting it; the momentum flux in a real
// plume peaks on the axis and decays faster than the top-hat profile beyond the first few
// exit diameters (entrainment), so (1) overestimates the load far downstream.
//
// Hit points: sphere tracing along each ray with the outline's signed distance (exact
// outside the union, primitive.h), from the first bounding sphere it enters, to 1e-6 m.
//
// Derivatives (T = Jet). The hit is solved on the values; the Jet hit point is the ray's
// intersection with the tangent plane at the value's hit point (x = o + t u,
// t = n·(x* − o)/(n·u)), exact to first order, and the normal is the primitive's analytic
// normal at that Jet point (SurfaceNormal), so the load (1) is differentiated through the
// firing body's pose, the gimbal and the half-angle (ray origins and directions), the
// target's pose and J. The ray set is piecewise: the derivative ignores rays entering or
// leaving the outline (each changes the load by J/N).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in
// impingement.cc.
#pragma once

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/geometry/clearance.h"
#include "sim/geometry/plume.h"
#include "sim/geometry/primitive.h"

namespace sepsim::sim {

struct ImpingementOptions {
  int rings = 8;       ///< rays over the exit disc: rings × sectors
  int sectors = 24;
  double hit_tolerance = 1e-6;  ///< [m] sphere tracing stops within this of the surface
  int max_steps = 400;          ///< per ray; a ray that has not hit then is a miss (grazing)
};

template <typename T>
struct ImpingementLoads {
  Vector3<T> F_B = Vector3<T>::Zero();  ///< [N] on the target, target body axes
  Vector3<T> M_B = Vector3<T>::Zero();  ///< [N m] about the target's origin, target axes
  int rays_hit = 0;                     ///< rays that met the outline
};

/// The load (1) of the plume (shape in the firing body's axes, plume.h; momentum flux J [N])
/// on the target outline. Empty outline or J ≤ 0: zero.
template <typename T>
ImpingementLoads<T> PlumeImpingement(const PlumeShape<T>& plume, const BodyPose<T>& pose_firing,
                                     const T& momentum_flux, const Outline& target,
                                     const BodyPose<T>& pose_target,
                                     const ImpingementOptions& options = {});

/// The outward unit normal of the primitive at a point x_B on (or next to) its surface,
/// body axes, as a T function of x_B: analytic for capsule (x − its axis point), frustum
/// side, rounded box edges and ellipsoid (∇ of the quadric); flat faces and caps: the
/// value's normal. n_value: the closest-point normal at the value (ClosestSurfacePoint).
template <typename T>
Vector3<T> SurfaceNormal(const Primitive& primitive, const Vector3<T>& x_B,
                         const Vector3<double>& n_value);

}  // namespace sepsim::sim
