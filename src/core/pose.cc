#include "core/pose.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bigrasp {

Mat3 RotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 RpyFromRotation(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double roll, yaw;
  if (std::abs(std::cos(pitch)) > 1e-9) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: put everything into yaw
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return Vec3(roll, pitch, yaw);
}

Pose PoseFromXyzRpy(const Vec3& xyz, const Vec3& rpy) {
  Pose X = Pose::Identity();
  X.linear() = RotationFromRpy(rpy.x(), rpy.y(), rpy.z());
  X.translation() = xyz;
  return X;
}

Pose PoseFromXyzQuat(const Vec3& xyz, double qw, double qx, double qy, double qz) {
  Pose X = Pose::Identity();
  X.linear() = Quat(qw, qx, qy, qz).normalized().toRotationMatrix();
  X.translation() = xyz;
  return X;
}

std::array<double, 7> PoseToXyzQuat(const Pose& X) {
  Quat q(X.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 p = X.translation();
  return {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
}

Vec3 RotationLog(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Mat3 RotationExp(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Vec6 PoseErrorInA(const Pose& X_AB_target, const Pose& X_AB_actual) {
  Vec6 e;
  e.head<3>() = X_AB_target.translation() - X_AB_actual.translation();
  e.tail<3>() = RotationLog(X_AB_target.linear() * X_AB_actual.linear().transpose());
  return e;
}

Pose MoveLocal(const Pose& X_AB, const Vec6& twist_B) {
  Pose D = Pose::Identity();
  D.linear() = RotationExp(twist_B.tail<3>());
  D.translation() = twist_B.head<3>();
  return X_AB * D;
}

double TranslationDistance(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}

double RotationAngle(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

std::string FormatPose(const Pose& X) {
  const auto v = PoseToXyzQuat(X);
  std::ostringstream os;
  os.precision(6);
  os << "xyz(" << v[0] << ", " << v[1] << ", " << v[2] << ") q(" << v[3] << ", " << v[4] << ", " << v[5]
     << ", " << v[6] << ")";
  return os.str();
}

}  // namespace bigrasp
