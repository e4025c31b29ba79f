// Eigen aliases used throughout sepsim (after Drake's common/eigen_types.h).
// Fixed sizes for small objects; VectorX only for the whole-system state.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sepsim {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vector4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Matrix6 = Eigen::Matrix<T, 6, 6>;
template <typename T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using MatrixX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <typename T>
using Quaternion = Eigen::Quaternion<T>;

}  // namespace sepsim
