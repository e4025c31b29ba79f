// The joint solver (sim/mechanics/joint_solver.h) on a Model and its Data: the bodies'
// views (JointBodies) into model.bodies and data->bodies, and the solver's entry points
// with the Model/Data arguments the equations of motion, the outputs and the model
// builder have. Nothing is copied: the views are formed once per Data (JointBodiesOf).
#pragma once

#include <string>
#include <vector>

#include "sim/dynamics/model.h"
#include "sim/integrators/ode_system.h"
#include "sim/mechanics/joint_solver.h"

namespace sepsim::sim {

static_assert(kJointBodyStateSize == kBodyStateSize,
              "the joint solver reads the bodies' states in the layout of model.h");

/// The views of JointBodiesOf, formed into data->joint_bodies.
template <typename T>
SEPSIM_NOINLINE void FormJointBodies(const Model<T>& model, Data<T>* data) {
  JointBodiesCache<T>& c = data->joint_bodies;
  const std::size_t n = model.bodies.size();
  c.records.resize(n);
  for (std::size_t b = 0; b < n; ++b)
    c.records[b] = JointBody<T>{&model.bodies[b].name,
                                model.bodies[b].mass_model.enabled
                                    ? &data->bodies[b].mass_now  // variable mass: current
                                    : static_cast<const RigidBodyInertia<T>*>(&model.bodies[b]),
                                &data->bodies[b]};
  c.bodies = JointBodies<T>(c.records.data(), static_cast<int>(n));
  c.model_bodies = model.bodies.data();
  c.count = model.bodies.size();
  c.data_bodies = data->bodies.data();
}

/// The bodies of `model` as the joint solver sees them, with the per-call fields (R_WB,
/// a_W, alpha_B) those of *data: pointers to the elements of model.bodies and
/// data->bodies, kept in data->joint_bodies and formed again only when those vectors are
/// not the ones pointed into.
template <typename T>
SEPSIM_ALWAYS_INLINE const JointBodies<T>& JointBodiesOf(const Model<T>& model, Data<T>* data) {
  const JointBodiesCache<T>& c = data->joint_bodies;
  if (c.model_bodies != model.bodies.data() || c.count != model.bodies.size() ||
      c.data_bodies != data->bodies.data())
    FormJointBodies(model, data);
  return c.bodies;
}

/// ApplyJointReactions of joint_solver.h on model.mechanism and data->mechanism.
/// @pre data->bodies[b].a_W, alpha_B hold the unconstrained accelerations and R_WB the
///      attitude of x (EvaluateBody).
template <typename T>
RhsStatus ApplyJointReactions(const Model<T>& model, const T& t, const VectorX<T>& x,
                              Data<T>* data, bool loads = true) {
  return ApplyJointReactions(model.mechanism, JointBodiesOf(model, data), t, x,
                             &data->mechanism, loads);
}

/// ProjectOntoJoints of joint_solver.h on model.mechanism and data->mechanism.
template <typename T>
RhsStatus ProjectOntoJoints(const Model<T>& model, const T& t, VectorX<T>* x, Data<T>* data,
                            bool* changed) {
  return ProjectOntoJoints(model.mechanism, JointBodiesOf(model, data), t, x,
                           &data->mechanism, changed);
}

/// UpdateJointKinematics of joint_solver.h; bodies_evaluated: data->bodies[b].R_WB are
/// those of x (EvaluateBody ran for every body at x).
template <typename T>
void UpdateJointKinematics(const Model<T>& model, const T& t, const VectorX<T>& x,
                           Data<T>* data, bool bodies_evaluated) {
  UpdateJointKinematics(model.mechanism, JointBodiesOf(model, data), t, x, &data->mechanism,
                        bodies_evaluated);
}

/// MechanismEventFunctions of joint_solver.h into data->mechanism.event_values.
template <typename T>
void MechanismEventFunctions(const Model<T>& model, const T& t, const VectorX<T>& x,
                             Data<T>* data) {
  MechanismEventFunctions(model.mechanism, t, x, &data->mechanism);
}

/// AssembleJointChild of joint_solver.h at the model's start time.
template <typename T>
std::string AssembleJointChild(const Model<T>& model, int j, const T& theta0,
                               const T& theta_dot0, VectorX<T>* x) {
  return AssembleJointChild(model.mechanism, model.start_time, j, theta0, theta_dot0, x);
}

}  // namespace sepsim::sim
