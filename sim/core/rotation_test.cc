#include "sim/core/rotation.h"
#include "sim/core/rotation_vector.h"

#include <cmath>
#include <type_traits>

#include <gtest/gtest.h>

namespace sepsim {
namespace {

TEST(Rotation, Euler321RoundTrip) {
  const double roll = 0.3, pitch = -0.7, yaw = 2.1;
  const Matrix3<double> R = RotationFromEuler321(roll, pitch, yaw);
  const Vector3<double> e = Euler321FromRotation(R);
  EXPECT_NEAR(e[0], roll, 1e-14);
  EXPECT_NEAR(e[1], pitch, 1e-14);
  EXPECT_NEAR(e[2], yaw, 1e-14);
}

TEST(Rotation, QuaternionRateIsHalfQuaternionProduct) {
  // q̇ = ½ q ⊗ (0, ω): compare against Eigen's quaternion product.
  const Quaternion<double> q = Quaternion<double>(0.9, 0.1, -0.3, 0.2).normalized();
  const Vector3<double> w(0.4, -1.2, 0.7);
  const Quaternion<double> p = q * Quaternion<double>(0.0, w.x(), w.y(), w.z());
  const Vector4<double> qd = QuaternionRate(Vector4<double>(q.w(), q.x(), q.y(), q.z()), w);
  EXPECT_NEAR(qd[0], 0.5 * p.w(), 1e-15);
  EXPECT_NEAR(qd[1], 0.5 * p.x(), 1e-15);
  EXPECT_NEAR(qd[2], 0.5 * p.y(), 1e-15);
  EXPECT_NEAR(qd[3], 0.5 * p.z(), 1e-15);
}

TEST(Rotation, MatrixOfADriftedQuaternionIsThatOfTheUnitQuaternion) {
  // Independent reference: Eigen's rotation of the normalised quaternion. The entries are
  // O(1) sums of a few products: agreement to a few ulps (1e-15), and R orthonormal.
  for (const double scale : {1.0, 1.0 + 1e-6, 0.97, 1.3}) {
    const Quaternion<double> unit = Quaternion<double>(0.9, 0.1, -0.3, 0.25).normalized();
    const Vector4<double> q = scale * Vector4<double>(unit.w(), unit.x(), unit.y(), unit.z());
    const Matrix3<double> R = RotationFromQuaternion(q);
    EXPECT_LT((R - unit.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-15) << "|q| = " << scale;
    EXPECT_LT((R.transpose() * R - Matrix3<double>::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(Rotation, MatrixDerivativesMatchCentralDifferences) {
  // dR/dq of a drifted quaternion against central differences (h = 1e-6 on O(1) values:
  // truncation ~h² ≈ 1e-12, rounding ~1e-16/h ≈ 1e-10; a wrong derivative is O(1)).
  const Vector4<double> q0(0.9, 0.1, -0.3, 0.25);
  Vector4<Jet8> qj;
  for (int i = 0; i < 4; ++i) qj[i] = Jet8(q0[i], i);
  const Matrix3<Jet8> Rj = RotationFromQuaternion(qj);
  const double h = 1e-6;
  for (int i = 0; i < 4; ++i) {
    Vector4<double> qp = q0, qm = q0;
    qp[i] += h;
    qm[i] -= h;
    const Matrix3<double> cd = (RotationFromQuaternion(qp) - RotationFromQuaternion(qm)) / (2.0 * h);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(Rj(r, c).v[i], cd(r, c), 1e-8) << "dR(" << r << "," << c << ")/dq" << i;
  }
}

TEST(Rotation, JetMatrixEqualsJetArithmeticThroughTheUnitQuaternion) {
  // The Jet specialisation (value from the double function, derivatives by the linear map
  // of the normalisation and of R) against plain Jet arithmetic through Eigen's
  // normalized().toRotationMatrix(), with eight arbitrary directions mixing radial and
  // tangential parts. Both are a few dozen O(1) operations: agreement to 1e-14 absolute
  // (a sign or index slip is O(1)). Values: bit for bit those of the double function.
  for (const double scale : {1.0, 1.0 + 1e-6, 0.97, 1.3}) {
    const Vector4<double> q0 = scale * Vector4<double>(0.9, 0.1, -0.3, 0.25).normalized();
    Vector4<Jet8> qj;
    for (int i = 0; i < 4; ++i) {
      qj[i] = Jet8(q0[i]);
      for (int k = 0; k < 8; ++k) qj[i].v[k] = std::sin(1.0 + 3.0 * i + 7.0 * k);
    }
    const Matrix3<Jet8> R = RotationFromQuaternion(qj);
    const Matrix3<Jet8> ref =
        Quaternion<Jet8>(qj[0], qj[1], qj[2], qj[3]).normalized().toRotationMatrix();
    const Matrix3<double> R0 = RotationFromQuaternion(q0);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(R(r, c).a, R0(r, c));
        EXPECT_LT((R(r, c).v - ref(r, c).v).cwiseAbs().maxCoeff(), 1e-14)
            << "R(" << r << "," << c << "), |q| = " << scale;
      }
  }
}

TEST(Rotation, JetMatrixOfTheZeroQuaternionIsFinite) {
  // No attitude at all (q = 0, e.g. an unset state): like Eigen's normalized(), R = I and
  // the derivatives stay finite (a division by |q| would make them NaN).
  Vector4<Jet8> q;
  for (int i = 0; i < 4; ++i) q[i] = Jet8(0.0, i);
  const Matrix3<Jet8> R = RotationFromQuaternion(q);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(R(r, c).a, r == c ? 1.0 : 0.0);
      EXPECT_TRUE(R(r, c).v.allFinite());
    }
}

TEST(Rotation, DriftedQuaternionIsRescaledOnlyBeyondTheTolerance) {
  const Vector4<double> unit = Vector4<double>(0.9, 0.1, -0.3, 0.2).normalized();
  Vector4<double> q = unit * (1.0 + 0.5 * kQuaternionNormTolerance);
  EXPECT_FALSE(NormalizeDriftedQuaternion(&q));
  EXPECT_EQ(q, unit * (1.0 + 0.5 * kQuaternionNormTolerance));  // untouched
  q = unit * (1.0 + 2.0 * kQuaternionNormTolerance);
  EXPECT_TRUE(NormalizeDriftedQuaternion(&q));
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_LT((q - unit).norm(), 1e-15);  // the same attitude
  q = unit * (1.0 + 1e-12);
  EXPECT_TRUE(NormalizeDriftedQuaternion(&q, 0.0));  // tolerance 0: always
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
}

TEST(Rotation, RescaledQuaternionDerivativesMatchCentralDifferences) {
  // d(q/|q|)/dq against central differences of the double function; the Jet seeds the
  // four components. h = 1e-6 on O(1) values: truncation ~h² ≈ 1e-12, rounding
  // ~1e-16/h ≈ 1e-10, so 1e-8 is a safe bound that still sees a wrong derivative (O(1)).
  const Vector4<double> q0(0.9, 0.1, -0.3, 0.25);  // |q| = 0.99 (drifted)
  Vector4<Jet8> qj;
  for (int i = 0; i < 4; ++i) qj[i] = Jet8(q0[i], i);
  ASSERT_TRUE(NormalizeDriftedQuaternion(&qj));
  const double h = 1e-6;
  for (int i = 0; i < 4; ++i) {
    Vector4<double> qp = q0, qm = q0;
    qp[i] += h;
    qm[i] -= h;
    ASSERT_TRUE(NormalizeDriftedQuaternion(&qp));
    ASSERT_TRUE(NormalizeDriftedQuaternion(&qm));
    const Vector4<double> cd = (qp - qm) / (2.0 * h);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(qj[k].v[i], cd[k], 1e-8) << "d q" << k << "/d q" << i;
  }
}

TEST(RotationVector, ATurnAboutOneAxisIsThatTurnsAngle) {
  // Exact by construction (θ = 2 atan2(|v|, w) v/|v| of q = (cos φ/2, sin φ/2 n)); 1e-14 is
  // rounding of the quaternion extraction. The 3-2-1 Euler angles of the 120° pitch turn are
  // (180°, 60°, 180°): a law fed those would see roll and yaw errors of 180°.
  for (double a : {1e-9, 0.3, 1.5707963267948966, 2.0943951023931953, 3.1}) {
    const Vector3<double> x = RotationVectorFromRotation(RotX(a));
    const Vector3<double> y = RotationVectorFromRotation(RotY(a));
    const Vector3<double> z = RotationVectorFromRotation(RotZ(-a));
    EXPECT_NEAR(x[0], a, 1e-14);
    EXPECT_NEAR(y[1], a, 1e-14);
    EXPECT_NEAR(z[2], -a, 1e-14);
    EXPECT_NEAR(x[1], 0.0, 1e-14);
    EXPECT_NEAR(y[0], 0.0, 1e-14);
    EXPECT_NEAR(y[2], 0.0, 1e-14);
  }
  const Vector3<double> e = Euler321FromRotation(RotY(2.0943951023931953));
  EXPECT_NEAR(std::abs(e[0]), M_PI, 1e-12);  // the Euler representation's jump, for contrast
}

TEST(RotationVector, RoundTripsThroughAngleAxis) {
  // An independent construction: Eigen's AngleAxis of |θ| about θ/|θ| (|θ| < π).
  for (const Vector3<double>& t : {Vector3<double>(0.4, -1.1, 0.7), Vector3<double>(-2.0, 0.5, 1.9),
                                   Vector3<double>(1e-5, -2e-5, 3e-6)}) {
    const Matrix3<double> R = Eigen::AngleAxis<double>(t.norm(), t.normalized()).toRotationMatrix();
    const Vector3<double> back = RotationVectorFromRotation(R);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], t[i], 1e-13) << i;
  }
}

TEST(RotationVector, EqualsTheEulerAnglesToFirstOrder) {
  // θ − (φ, θ_E, ψ) is second order in the angles: at 1e-3 rad, ≤ ~1e-6 rad (a product of
  // two angles); a first-order mismatch (a wrong sign or axis) would be ~1e-3.
  const double roll = 1e-3, pitch = -0.8e-3, yaw = 0.6e-3;
  const Vector3<double> t = RotationVectorFromRotation(RotationFromEuler321(roll, pitch, yaw));
  EXPECT_NEAR(t[0], roll, 1e-6);
  EXPECT_NEAR(t[1], pitch, 1e-6);
  EXPECT_NEAR(t[2], yaw, 1e-6);
}

TEST(RotationVector, JetDerivativesMatchCentralDifferencesThroughEulerSingularityAndZero) {
  // θ(R_y(pitch) R_x(roll) R_z(yaw)) w.r.t. (roll, pitch, yaw) at 90° of pitch (where the
  // Euler angles' derivatives are infinite), at zero (the series branch) and at a generic
  // attitude. h = 1e-6 on O(1) values: truncation ~h² ≈ 1e-12, rounding ~1e-16/h ≈ 1e-10;
  // a wrong derivative is O(1).
  auto rv = [](const auto& r, const auto& p, const auto& y) {
    using S = std::decay_t<decltype(r)>;
    return RotationVectorFromRotation(Matrix3<S>(RotY(p) * RotX(r) * RotZ(y)));
  };
  for (const Vector3<double>& a0 : {Vector3<double>(0.0, M_PI / 2, 0.0), Vector3<double>(0.0, 0.0, 0.0),
                                    Vector3<double>(0.3, -1.2, 0.5)}) {
    const Vector3<Jet8> tj = rv(Jet8(a0[0], 0), Jet8(a0[1], 1), Jet8(a0[2], 2));
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vector3<double> ap = a0, am = a0;
      ap[i] += h;
      am[i] -= h;
      const Vector3<double> cd = (rv(ap[0], ap[1], ap[2]) - rv(am[0], am[1], am[2])) / (2.0 * h);
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(IsFiniteScalar(tj[k])) << "at " << a0.transpose();
        EXPECT_NEAR(tj[k].v[i], cd[k], 1e-8) << "dθ" << k << "/da" << i << " at " << a0.transpose();
      }
    }
  }
}

TEST(Scalar, SafeNormHasFiniteDerivativeAtZero) {
  Vector3<Jet8> v(Jet8(0.0, 0), Jet8(0.0, 1), Jet8(0.0, 2));
  const Jet8 n = SafeNorm(v);
  EXPECT_TRUE(IsFiniteScalar(n));
  EXPECT_EQ(n.a, 0.0);
}

}  // namespace
}  // namespace sepsim
