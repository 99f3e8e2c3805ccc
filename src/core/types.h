// Common math types. Frame notation (docs/notation.md): X_AB is the pose of frame B measured in
// frame A; p_AQ_A is point Q measured from A's origin, expressed in A. SI units, radians.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bigrasp {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using VecX = Eigen::VectorXd;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using MatX = Eigen::MatrixXd;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Quat = Eigen::Quaterniond;
/// A rigid transform. Name every instance X_AB (pose of B in A).
using Pose = Eigen::Isometry3d;

}  // namespace bigrasp
