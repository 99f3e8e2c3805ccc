#include "render/camera.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace bigrasp::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

void CheckIntrinsics(const char* op, double fov_y, int width, int height) {
  if (!(fov_y > 0.0 && fov_y < kPi)) Fail(op, ": fov_y ", fov_y, " rad; expected in (0, pi)");
  if (width <= 0 || height <= 0) Fail(op, ": image size ", width, " x ", height, "; expected positive");
}

// Rotation R_WV whose z is `forward` and whose -y is as close to up_W as possible.
Mat3 ViewRotation(const Vec3& forward_W, const Vec3& up_W) {
  const Vec3 z = forward_W.normalized();
  Vec3 up = up_W;
  if (up.norm() < 1e-12 || z.cross(up.normalized()).norm() < 1e-6) {
    // Up is zero or parallel to the view direction: take the world axis least aligned with z.
    Eigen::Index k;
    z.cwiseAbs().minCoeff(&k);
    up = Vec3::Unit(k);
  }
  const Vec3 x = z.cross(up).normalized();  // right (with y down, x = y cross z = -up cross z)
  const Vec3 y = z.cross(x);                // down
  Mat3 R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

}  // namespace

Camera Camera::LookAt(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W, double fov_y,
                      int width, int height) {
  CheckIntrinsics("camera look-at", fov_y, width, height);
  const Vec3 forward = target_W - eye_W;
  if (!(forward.norm() > 0.0)) Fail("camera look-at: eye and target coincide at ", eye_W.transpose());
  Camera cam;
  cam.X_WV.linear() = ViewRotation(forward, up_W);
  cam.X_WV.translation() = eye_W;
  cam.fov_y = fov_y;
  cam.width = width;
  cam.height = height;
  return cam;
}

Camera Camera::Fit(const Eigen::AlignedBox3d& bounds_W, const Vec3& view_dir_W, const Vec3& up_W,
                   int width, int height, double fov_y, double margin) {
  CheckIntrinsics("camera fit", fov_y, width, height);
  if (bounds_W.isEmpty()) Fail("camera fit: empty bounding box (nothing to look at)");
  if (!(view_dir_W.norm() > 0.0)) Fail("camera fit: zero view direction");
  if (!(margin >= 0.0 && margin < 0.9)) Fail("camera fit: margin ", margin, "; expected in [0, 0.9)");
  Camera cam;
  cam.fov_y = fov_y;
  cam.width = width;
  cam.height = height;
  const Mat3 R_WV = ViewRotation(view_dir_W, up_W);
  const Vec3 c = bounds_W.center();
  const double ty = std::tan(0.5 * fov_y) * (1.0 - margin);
  const double tx = ty * width / height;
  // Corner q at local (x, y, z) = R_VW (q - c) is inside when |x| <= tx (d + z) and |y| <= ty (d + z).
  double d = 0.0;
  double z_min = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 q = bounds_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    const Vec3 v = R_WV.transpose() * (q - c);
    d = std::max({d, std::abs(v.x()) / tx - v.z(), std::abs(v.y()) / ty - v.z()});
    z_min = std::min(z_min, v.z());
  }
  const double diag = std::max(bounds_W.diagonal().norm(), 1e-9);
  d = std::max(d, -z_min + 1e-3 * diag);  // keep the eye outside the box
  cam.X_WV.linear() = R_WV;
  cam.X_WV.translation() = c - d * R_WV.col(2);
  return cam;
}

Camera Camera::FitOrthographic(const Eigen::AlignedBox3d& bounds_W, const Vec3& view_dir_W, const Vec3& up_W,
                               int width, int height, double margin) {
  Camera cam = Fit(bounds_W, view_dir_W, up_W, width, height, 0.6, margin);  // validates the input
  const Mat3& R_WV = cam.X_WV.linear();
  const Vec3 c = bounds_W.center();
  double half_x = 0.0, half_y = 0.0, half_z = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 v = R_WV.transpose() * (bounds_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)) - c);
    half_x = std::max(half_x, std::abs(v.x()));
    half_y = std::max(half_y, std::abs(v.y()));
    half_z = std::max(half_z, std::abs(v.z()));
  }
  const double scale = 1.0 - margin;
  cam.ortho_height = std::max({2.0 * half_y / scale, 2.0 * half_x * height / (width * scale), 1e-9});
  cam.X_WV.translation() = c - (half_z + 0.05 * cam.ortho_height + 1e-6) * R_WV.col(2);
  return cam;
}

double Camera::FocalPixels() const { return 0.5 * height / std::tan(0.5 * fov_y); }

Vec3 Camera::RayOrigin(double px, double py) const {
  if (!Orthographic()) return X_WV.translation();
  const double m_per_px = ortho_height / height;
  return X_WV * Vec3((px - 0.5 * width) * m_per_px, (py - 0.5 * height) * m_per_px, 0.0);
}

Vec3 Camera::RayDirection(double px, double py) const {
  if (Orthographic()) return X_WV.linear().col(2);
  const double f = FocalPixels();
  const Vec3 d_V((px - 0.5 * width) / f, (py - 0.5 * height) / f, 1.0);
  return (X_WV.linear() * d_V).normalized();
}

bool Camera::Project(const Vec3& p_W, Eigen::Vector2d* pixel) const {
  const Vec3 p_V = X_WV.inverse() * p_W;
  if (!(p_V.z() > 0.0)) return false;
  if (Orthographic()) {
    const double px_per_m = height / ortho_height;
    *pixel = Eigen::Vector2d(0.5 * width + px_per_m * p_V.x(), 0.5 * height + px_per_m * p_V.y());
    return true;
  }
  const double f = FocalPixels();
  *pixel = Eigen::Vector2d(0.5 * width + f * p_V.x() / p_V.z(), 0.5 * height + f * p_V.y() / p_V.z());
  return true;
}

}  // namespace bigrasp::render
