// Test support (not part of the library): a cluster built by BuildModel with joints, plus a
// constant body-axis force on chosen bodies (engine thrust through the CG, without the
// propulsion models), as an OdeSystem that uses the joint solver exactly as MultibodySystem
// does.
#pragma once

#include <string>
#include <vector>

#include "sim/core/rotation.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/integrators/integrator.h"
#include "sim/dynamics/joints.h"
#include "sim/problem/problem.h"

namespace sepsim::testing {

/// Body problem with a diagonal inertia, CG at its reference origin.
inline sim::BodyProblem PlainBody(const std::string& name, double mass, double Ixx, double Iyy,
                                  double Izz) {
  sim::BodyProblem b;
  b.name = name;
  b.mass = mass;
  b.Ixx = Ixx;
  b.Iyy = Iyy;
  b.Izz = Izz;
  return b;
}

/// Reference coordinates (station, BL, WL) of a point given in body axes from the CG of a
/// body whose cg_reference is zero.
inline std::array<double, 3> RefFromBody(double x, double y, double z) { return {-x, y, -z}; }

/// Core pivot at (x, 0, z) of the core axes rolled by `roll` (AHINGE), as reference
/// coordinates of a core whose cg_reference is zero.
inline std::array<double, 3> RolledCorePoint(double roll, double x, double z) {
  const Vector3<double> p = RotX(roll) * Vector3<double>(x, 0.0, z);
  return RefFromBody(p[0], p[1], p[2]);
}

/// Vacuum, no gravity, flat Earth: only joints and the applied thrust act.
inline sim::Problem VacuumProblem() {
  sim::Problem p;
  p.name = "cluster";
  p.earth.shape = sim::EarthProblem::Shape::kFlat;
  p.gravity.model = sim::GravityProblem::Model::kConstant;
  p.gravity.g0 = 0.0;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  p.integrator.rtol = 1e-11;
  p.integrator.atol = 1e-11;
  p.integrator.event_tolerance = 1e-12;
  p.output.interval = 0.1;
  return p;
}

/// A revolute hinge released at θ ≥ theta_r (interlocking hinge), then free.
inline sim::JointProblem Hinge(const std::string& name, const std::string& parent,
                               const std::string& child, double roll,
                               const std::array<double, 3>& p_ref, const std::array<double, 3>& q_ref,
                               double theta_r) {
  sim::JointProblem j;
  j.name = name;
  j.parent = parent;
  j.child = child;
  j.roll = roll;
  j.parent_point = p_ref;
  j.child_point = q_ref;
  sim::JointPhaseProblem hinge;
  hinge.type = sim::JointType::kRevolute;
  sim::JointConditionProblem c;
  c.kind = sim::JointConditionProblem::Kind::kAngle;
  c.threshold = theta_r;
  hinge.until.push_back(c);
  sim::JointPhaseProblem free;
  free.type = sim::JointType::kFree;
  j.phases = {hinge, free};
  return j;
}

template <typename T>
class ThrustedCluster final : public sim::OdeSystem<T> {
 public:
  /// thrust_B[b]: constant force [N] in body b's axes through its CG.
  ThrustedCluster(const sim::Model<T>& model, std::vector<Vector3<double>> thrust_B)
      : model_(model), data_(model), thrust_B_(std::move(thrust_B)) {
    for (const sim::JointEventRef& e : model.mechanism.events) {
      sim::EventSpec s;
      s.name = e.name;
      s.direction = sim::EventDirection::kRising;
      specs_.push_back(s);
    }
  }
  int StateSize() const override { return model_.StateSize(); }

  sim::RhsStatus Accelerations(const T& t, const VectorX<T>& x) {
    const int n = static_cast<int>(model_.bodies.size());
    for (int b = 0; b < n; ++b) {
      sim::RhsStatus s = sim::EvaluateBody(model_, b, t, x, &data_);
      if (!s.ok) return s;
      sim::BodyData<T>& bd = data_.bodies[b];
      if (b < static_cast<int>(thrust_B_.size()))
        bd.F_total_W += bd.R_WB * thrust_B_[b].cast<T>();
      const Vector3<T> w_B = x.template segment<3>(model_.BodyOffset(b) + 10);
      bd.a_W = bd.F_total_W / model_.bodies[b].mass + bd.g_W;
      bd.alpha_B = model_.bodies[b].I_inv_B * (bd.M_total_B - w_B.cross(Vector3<T>(model_.bodies[b].I_B * w_B)));
    }
    if (model_.mechanism.joints.empty()) return sim::RhsStatus{};
    return sim::ApplyJointReactions(model_, t, x, &data_);
  }
  /// Accelerations plus the joints' θ, θ̇, L1, L̇1 (what the outputs read).
  sim::RhsStatus Evaluate(const T& t, const VectorX<T>& x) {
    sim::RhsStatus s = Accelerations(t, x);
    if (!model_.mechanism.joints.empty()) sim::UpdateJointKinematics(model_, t, x, &data_, false);
    return s;
  }

  sim::RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    sim::RhsStatus s = Accelerations(t, x);
    if (!s.ok) return s;
    for (int b = 0; b < static_cast<int>(model_.bodies.size()); ++b) {
      const int o = model_.BodyOffset(b);
      const Vector3<T> w_B = x.template segment<3>(o + 10);
      xdot->template segment<3>(o) = x.template segment<3>(o + 3);
      xdot->template segment<3>(o + 3) = data_.bodies[b].a_W;
      xdot->template segment<4>(o + 6) = QuaternionRate(Vector4<T>(x.template segment<4>(o + 6)), w_B);
      xdot->template segment<3>(o + 10) = data_.bodies[b].alpha_B;
    }
    return s;
  }
  const std::vector<sim::EventSpec>& Events() const override { return specs_; }
  void Values(const T& t, const VectorX<T>& x) {
    if (model_.mechanism.has_load_conditions) Accelerations(t, x);
    sim::MechanismEventFunctions(model_, t, x, &data_);
  }
  void EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) override {
    Values(t, x);
    for (int e = 0; e < static_cast<int>(specs_.size()); ++e) (*g)[e] = data_.mechanism.event_values[e];
  }
  sim::EventAction HandleEvent(int k, const T& t, VectorX<T>* x) override {
    const sim::JointEventRef& ref = model_.mechanism.events[k];
    std::vector<std::string> names;
    if (data_.mechanism.joints[ref.joint].phase == ref.phase)
      sim::AdvanceJointPhase(model_.mechanism, ref.joint, &data_.mechanism, &names);
    sim::SettleMechanism(model_.mechanism, &data_.mechanism, names, [&] { Values(t, *x); });
    event_times.push_back(t);
    event_joints.push_back(ref.joint);
    return sim::EventAction::kRestart;
  }
  sim::RhsStatus Project(const T& t, VectorX<T>* x, bool* changed) override {
    const bool normalized = sim::NormalizeDriftedAttitudes(model_, x);  // as MultibodySystem
    *changed = false;
    sim::RhsStatus status;
    if (model_.mechanism.project) status = sim::ProjectOntoJoints(model_, t, x, &data_, changed);
    *changed = *changed || normalized;
    return status;
  }
  void Output(const T& t, const VectorX<T>& x) override {
    Evaluate(t, x);
    times.push_back(t);
    states.push_back(x);
    joints.push_back(data_.mechanism.joints);
  }

  sim::Data<T>& data() { return data_; }
  std::vector<T> times;
  std::vector<VectorX<T>> states;
  std::vector<std::vector<sim::JointState<T>>> joints;
  std::vector<T> event_times;
  std::vector<int> event_joints;

 private:
  const sim::Model<T>& model_;
  sim::Data<T> data_;
  std::vector<Vector3<double>> thrust_B_;
  std::vector<sim::EventSpec> specs_;
};

}  // namespace sepsim::testing
