// Pose helpers. Conventions: quaternions (w, x, y, z); roll-pitch-yaw is R = Rz(yaw) Ry(pitch) Rx(roll)
// (URDF's convention). Twists and pose errors are (v, w): linear first, then angular, in the frame
// named by the caller.
#pragma once

#include <array>
#include <string>

#include "core/types.h"

namespace bigrasp {

/// R = Rz(yaw) * Ry(pitch) * Rx(roll), as in URDF <origin rpy>.
Mat3 RotationFromRpy(double roll, double pitch, double yaw);
/// Inverse of RotationFromRpy; pitch in [-pi/2, pi/2].
Vec3 RpyFromRotation(const Mat3& R);
Pose PoseFromXyzRpy(const Vec3& xyz, const Vec3& rpy);
/// Pose from translation and unit quaternion (w, x, y, z); the quaternion is normalised.
Pose PoseFromXyzQuat(const Vec3& xyz, double qw, double qx, double qy, double qz);
/// 7 numbers: x y z qw qx qy qz, with qw >= 0 (canonical sign).
std::array<double, 7> PoseToXyzQuat(const Pose& X);

/// Rotation vector (axis * angle, angle in [0, pi]) of R.
Vec3 RotationLog(const Mat3& R);
/// Rotation matrix for rotation vector w.
Mat3 RotationExp(const Vec3& w);

/// Error of X_AB_actual relative to X_AB_target, expressed in A: (p_target - p_actual,
/// log(R_target R_actual^T)). Zero iff equal. This is the quantity IK drives to zero.
Vec6 PoseErrorInA(const Pose& X_AB_target, const Pose& X_AB_actual);

/// Applies a small motion (v, w) expressed in frame B's own axes to X_AB: X_AB * Exp(twist).
Pose MoveLocal(const Pose& X_AB, const Vec6& twist_B);

/// Translation distance and rotation angle between two poses of the same frame.
double TranslationDistance(const Pose& a, const Pose& b);
double RotationAngle(const Pose& a, const Pose& b);

std::string FormatPose(const Pose& X);

}  // namespace bigrasp
