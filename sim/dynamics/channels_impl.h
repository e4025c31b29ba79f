// Output channels of the multibody model: definitions and evaluation.
#pragma once

#include <cmath>

#include "sim/core/rotation.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::sim {

namespace channel_units {
inline constexpr double kFt = 1.0 / 0.3048;
inline constexpr double kDeg = 180.0 / M_PI;
inline constexpr double kLbf = 1.0 / 4.4482216152605;
inline constexpr double kPsf = 0.3048 * 0.3048 / 4.4482216152605;
inline constexpr double kSlugPerFt3 = 0.3048 * 0.3048 * 0.3048 / 14.593902937206364;
inline constexpr double kRankine = 1.8;
}  // namespace channel_units

template <typename T>
std::vector<Channel> ModelChannels(const Model<T>& model) {
  using namespace channel_units;
  std::vector<Channel> c;
  c.push_back({"time", "s", 1.0, "s", 1.0});
  const bool round = model.env.shape != EarthProblem::Shape::kFlat;
  for (const BodyModel<T>& body : model.bodies) {
    const std::string& n = body.name;
    auto add = [&](const std::string& q, const char* si, double si_s, const char* us, double us_s) {
      c.push_back({n + "." + q, si, si_s, us, us_s});
    };
    for (const char* a : {"x", "y", "z"}) add(a, "m", 1.0, "ft", kFt);
    for (const char* a : {"vx", "vy", "vz"}) add(a, "m/s", 1.0, "ft/s", kFt);
    if (round)
      for (const char* a : {"ecef_x", "ecef_y", "ecef_z"}) add(a, "m", 1.0, "ft", kFt);
    add("latitude", "deg", kDeg, "deg", kDeg);
    add("longitude", "deg", kDeg, "deg", kDeg);
    add("altitude", "m", 1.0, "ft", kFt);
    for (const char* a : {"v_north", "v_east", "v_down"}) add(a, "m/s", 1.0, "ft/s", kFt);
    for (const char* a : {"roll", "pitch", "yaw"}) add(a, "deg", kDeg, "deg", kDeg);
    for (const char* a : {"p", "q", "r"}) add(a, "deg/s", kDeg, "deg/s", kDeg);
    add("alpha", "deg", kDeg, "deg", kDeg);
    add("beta", "deg", kDeg, "deg", kDeg);
    add("airspeed", "m/s", 1.0, "ft/s", kFt);
    add("mach", "-", 1.0, "-", 1.0);
    add("qbar", "Pa", 1.0, "psf", kPsf);
    add("density", "kg/m^3", 1.0, "slug/ft^3", kSlugPerFt3);
    add("pressure", "Pa", 1.0, "psf", kPsf);
    add("temperature", "K", 1.0, "degR", kRankine);
    add("speed_of_sound", "m/s", 1.0, "ft/s", kFt);
    add("gravity_down", "m/s^2", 1.0, "ft/s^2", kFt);
    for (const char* a : {"aero_fx", "aero_fy", "aero_fz"}) add(a, "N", 1.0, "lbf", kLbf);
    for (const char* a : {"aero_l", "aero_m", "aero_n"}) add(a, "N*m", 1.0, "ft*lbf", kLbf * kFt);
  }
  return c;
}

template <typename T>
void ComputeChannels(const Model<T>& model, const T& t, const VectorX<T>& x, Data<T>* data,
                     T* out) {
  int k = 0;
  out[k++] = t;
  const bool round = model.env.shape != EarthProblem::Shape::kFlat;
  for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
    EvaluateBody(model, b, t, x, data);
    const BodyData<T>& bd = data->bodies[b];
    const int o = model.BodyOffset(b);
    for (int i = 0; i < 6; ++i) out[k++] = x[o + i];
    if (round)
      for (int i = 0; i < 3; ++i) out[k++] = bd.p_E[i];
    out[k++] = bd.latitude;
    out[k++] = bd.longitude;
    out[k++] = bd.altitude;
    const Vector3<T> v_N = bd.R_WN.transpose() * bd.v_rel_W;
    for (int i = 0; i < 3; ++i) out[k++] = v_N[i];
    const Matrix3<T> R_NB = bd.R_WN.transpose() * bd.R_WB;
    const Vector3<T> euler = Euler321FromRotation(R_NB);
    for (int i = 0; i < 3; ++i) out[k++] = euler[i];
    for (int i = 0; i < 3; ++i) out[k++] = x[o + 10 + i];
    const AeroInputs<T>& in = bd.aero_in;
    out[k++] = in.alpha;
    out[k++] = in.beta;
    out[k++] = in.airspeed;
    out[k++] = in.mach;
    out[k++] = in.qbar;
    out[k++] = bd.density;
    out[k++] = bd.pressure;
    out[k++] = bd.temperature;
    out[k++] = bd.speed_of_sound;
    out[k++] = (bd.R_WN.transpose() * bd.g_W)[2];
    for (int i = 0; i < 3; ++i) out[k++] = bd.F_aero_B[i];
    for (int i = 0; i < 3; ++i) out[k++] = bd.M_aero_B[i];
  }
}

}  // namespace sepsim::sim
