// Environment at a body: Earth-fixed position, geodetic coordinates, local NED axes,
// Earth-relative velocity, wind, gravitation and atmosphere, from its state in W.
//
// Flat Earth: W is the local NED frame at altitude 0 (altitude = −z), non-rotating.
// Round Earth: W is ECI; ECEF = R_EI(t) ECI, v_rel = v − ω × p (in W).
#pragma once

#include <cmath>

#include "sim/core/rotation.h"
#include "sim/dynamics/model.h"
#include "sim/environment/wind.h"

namespace sepsim::sim {

/// α, β of the air-relative velocity in->v_air_B (speed in->airspeed); both are undefined
/// at rest and set to zero there (q̄ = 0 too) so derivatives stay finite.
template <typename T>
void AirAngles(AeroInputs<T>* in) {
  using std::asin;
  using std::atan2;
  const T uw2 = in->v_air_B[0] * in->v_air_B[0] + in->v_air_B[2] * in->v_air_B[2];
  in->alpha = ValueOf(uw2) > 0.0 ? T(atan2(in->v_air_B[2], in->v_air_B[0])) : T(0.0);
  in->beta = ValueOf(in->airspeed) > 0.0
                 ? T(asin(Clamp(T(in->v_air_B[1] / in->airspeed), -1.0, 1.0)))
                 : T(0.0);
}

template <typename T>
void EvaluateEnvironment(const EnvironmentModel& env, const T& t, const Vector3<T>& p_W,
                         const Vector3<T>& v_W, BodyData<T>* bd) {
  using std::atan2;
  using std::sqrt;
  // What this environment keeps constant is written on a BodyData's first
  // evaluation only (bd->environment_constants; the environment of a Data never changes):
  // re-writing R_WN, the zero wind, a constant g and an absent atmosphere's air state as
  // Jets took ≈ 4 % of a Jet8 vacuum cluster run.
  const bool flat = env.shape == EarthProblem::Shape::kFlat;
  const bool calm = env.wind.steady_N.isZero(0.0) && env.wind.shear_N.isZero(0.0);
  const bool write_constants = !bd->environment_constants;
  if (flat) {
    bd->p_E = p_W;
    bd->altitude = -p_W[2];
    bd->v_rel_W = v_W;
    if (write_constants) {
      bd->latitude = T(0.0);
      bd->longitude = T(0.0);
      bd->R_WN.setIdentity();
    }
  } else {
    const Vector3<T> w_E_W(T(0.0), T(0.0), T(env.earth.rotation_rate));
    const Matrix3<T> R_WE = RotationEciFromEcef(t, env.earth.rotation_rate);
    bd->p_E = R_WE.transpose() * p_W;
    const Geodetic<T> geo = GeodeticFromEcef(bd->p_E, env.earth);
    bd->latitude = geo.latitude;
    bd->longitude = geo.longitude;
    bd->altitude = geo.altitude;
    bd->R_WN = R_WE * RotationEcefFromNed(geo.latitude, geo.longitude);
    bd->v_rel_W = v_W - w_E_W.cross(p_W);
  }
  // Wind (air velocity, NED) → W. [perf] Calm air (no steady wind, no shear: most runs)
  // is zero without the Jet arithmetic of a rotation (a 3×3 Jet product per body and
  // right-hand side, ≈ 5 % of a Jet8 cluster run).
  if (!calm)
    bd->wind_W = bd->R_WN * WindVelocityNed(bd->altitude, env.wind);
  else if (write_constants)
    bd->wind_W.setZero();
  // Gravitation.
  switch (env.gravity) {
    case GravityProblem::Model::kConstant:
      if (!flat || write_constants) bd->g_W = bd->R_WN.col(2) * env.g0;  // g0 along local down
      break;
    case GravityProblem::Model::kInverseSquare:
      bd->g_W = InverseSquareGravity(flat ? Vector3<T>(T(0.0), T(0.0), T(-env.earth.equatorial_radius) + p_W[2])
                                          : p_W,
                                     env.earth.gravitational_parameter);
      break;
    case GravityProblem::Model::kInverseSquareCentrifugal: {
      // Appendix B: magnitude along local down, inverse square minus the relief of the
      // horizontal Earth-relative speed.
      const Vector3<T> v_N = bd->R_WN.transpose() * bd->v_rel_W;
      const T v_h = SafeNorm(Vector3<T>(v_N[0], v_N[1], T(0.0)));
      const T speed = SafeNorm(v_N);
      const T gamma = ValueOf(speed) > 0.0 ? T(atan2(-v_N[2], v_h)) : T(0.0);
      const T g = CentrifugalReliefGravity(bd->altitude, speed, gamma, env.relief);
      bd->g_W = bd->R_WN * Vector3<T>(T(0.0), T(0.0), g);
      break;
    }
    case GravityProblem::Model::kJ2:
    case GravityProblem::Model::kJ2J3J4:
      // The zonal field is axisymmetric about the spin axis: the same in ECI and ECEF.
      bd->g_W = ZonalGravity(p_W, env.zonal);
      break;
  }
  // Atmosphere.
  switch (env.atmosphere) {
    case AtmosphereProblem::Model::kNone:
      if (write_constants) {
        bd->density = T(0.0);
        bd->pressure = T(0.0);
        bd->temperature = T(0.0);
        bd->speed_of_sound = T(1.0);
      }
      break;
    case AtmosphereProblem::Model::kUs1976:
    case AtmosphereProblem::Model::kExponential: {
      const AtmosphereState<T> atm =
          env.atmosphere == AtmosphereProblem::Model::kUs1976
              ? Us1976(bd->altitude, Us1976OutOfRange::kExtrapolate)
              : ExponentialAtmosphere(bd->altitude, env.exponential);
      bd->density = atm.density;
      bd->pressure = atm.pressure;
      bd->temperature = atm.temperature;
      bd->speed_of_sound = atm.speed_of_sound;
      break;
    }
  }
  bd->environment_constants = true;
}

}  // namespace sepsim::sim
