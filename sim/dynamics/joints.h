// The joint solver (sim/mechanics/joint_solver.h) on a Model and its Data: the bodies'
// views (JointBodies) into model.bodies and data->bodies, and the solver's entry points
// with the Model/Data arguments the equations of motion, the outputs and the model
// builder have. Nothing is copied: each call forms a few pointers.
#pragma once

#include <string>

#include "sim/dynamics/model.h"
#include "sim/integrators/ode_system.h"
#include "sim/mechanics/joint_solver.h"

namespace sepsim::sim {

static_assert(kJointBodyStateSize == kBodyStateSize,
              "the joint solver reads the bodies' states in the layout of model.h");

/// The bodies of `model` as the joint solver sees them, with the per-call fields (R_WB,
/// a_W, alpha_B) those of *data.
template <typename T>
JointBodies<T> JointBodiesOf(const Model<T>& model, Data<T>* data) {
  JointBodies<T> b;
  b.count = static_cast<int>(model.bodies.size());
  b.name = FieldsOf(model.bodies, &BodyModel<T>::name);
  b.mass = FieldsOf(model.bodies, &BodyModel<T>::mass);
  b.I_inv_B = FieldsOf(model.bodies, &BodyModel<T>::I_inv_B);
  b.inertia_diagonal = FieldsOf(model.bodies, &BodyModel<T>::inertia_diagonal);
  b.R_WB = FieldsOf(static_cast<const std::vector<BodyData<T>>&>(data->bodies), &BodyData<T>::R_WB);
  b.a_W = FieldsOf(data->bodies, &BodyData<T>::a_W);
  b.alpha_B = FieldsOf(data->bodies, &BodyData<T>::alpha_B);
  return b;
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
