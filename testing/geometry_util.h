// Helpers shared by the geometry unit tests: primitive builders and pose parameterisations
// for derivative checks. Test-only (no .cc, not in the library).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <functional>

#include "sim/core/rotation.h"
#include "sim/core/scalar.h"
#include "sim/geometry/clearance.h"
#include "sim/geometry/primitive.h"

namespace sepsim::sim::testing {

inline std::array<double, 3> A3(double x, double y, double z) { return {x, y, z}; }

inline PrimitiveProblem CapsuleP(std::array<double, 3> p0, std::array<double, 3> p1, double r) {
  PrimitiveProblem p;
  p.kind = PrimitiveProblem::Kind::kCapsule;
  p.end0_B = p0;
  p.end1_B = p1;
  p.radius = r;
  return p;
}
inline PrimitiveProblem SphereP(std::array<double, 3> c, double r) { return CapsuleP(c, c, r); }
inline PrimitiveProblem FrustumP(std::array<double, 3> p0, std::array<double, 3> p1, double r0,
                                 double r1) {
  PrimitiveProblem p;
  p.kind = PrimitiveProblem::Kind::kFrustum;
  p.end0_B = p0;
  p.end1_B = p1;
  p.radius0 = r0;
  p.radius1 = r1;
  return p;
}
inline PrimitiveProblem EllipsoidP(std::array<double, 3> c, std::array<double, 3> e,
                                   std::array<double, 3> euler = {0.0, 0.0, 0.0}) {
  PrimitiveProblem p;
  p.kind = PrimitiveProblem::Kind::kEllipsoid;
  p.center_B = c;
  p.half_extents = e;
  p.euler = euler;
  return p;
}
inline PrimitiveProblem BoxP(std::array<double, 3> c, std::array<double, 3> h, double rounding = 0.0,
                             std::array<double, 3> euler = {0.0, 0.0, 0.0}) {
  PrimitiveProblem p;
  p.kind = PrimitiveProblem::Kind::kBox;
  p.center_B = c;
  p.half_extents = h;
  p.radius = rounding;
  p.euler = euler;
  return p;
}

inline Outline MakeOutline(std::initializer_list<PrimitiveProblem> prims) {
  OutlineProblem o;
  o.primitives = prims;
  return CompileOutline(o);
}

/// Pose R_WB = R0 · Rz(q5) Ry(q4) Rx(q3), p_WB = p0 + (q0, q1, q2): six parameters around a
/// nominal pose, so a Jet can be seeded in each.
template <typename T>
BodyPose<T> PerturbedPose(const Matrix3<double>& R0, const Vector3<double>& p0,
                          const std::array<T, 6>& q) {
  BodyPose<T> pose;
  pose.R_WB = R0.cast<T>() * RotationFromEuler321(q[3], q[4], q[5]);
  pose.p_WB = p0.cast<T>() + Vector3<T>(q[0], q[1], q[2]);
  return pose;
}

/// Central-difference gradient of f over the six pose parameters, step h.
inline std::array<double, 6> CentralGradient6(const std::function<double(std::array<double, 6>)>& f,
                                              double h) {
  std::array<double, 6> g{};
  for (int k = 0; k < 6; ++k) {
    std::array<double, 6> qp{}, qm{};
    qp[k] = h;
    qm[k] = -h;
    g[k] = (f(qp) - f(qm)) / (2.0 * h);
  }
  return g;
}

/// Jet parameters with value 0 and derivative 1 in slot k.
inline std::array<Jet8, 6> SeededZero6() {
  std::array<Jet8, 6> q;
  for (int k = 0; k < 6; ++k) q[k] = Jet8(0.0, k);
  return q;
}

}  // namespace sepsim::sim::testing
