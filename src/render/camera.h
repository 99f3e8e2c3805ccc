// Pinhole camera. The camera frame V ("view") is OpenCV-like: x to the right of the image, y down the
// image, z along the viewing direction. X_WV is the pose of V in world W. Pixel (0, 0) is the
// top-left pixel; continuous pixel coordinates put pixel (i, j)'s centre at (i + 0.5, j + 0.5).
#pragma once

#include "core/types.h"

namespace bigrasp::render {

struct Camera {
  Pose X_WV = Pose::Identity();
  double fov_y = 0.6;  // full vertical field of view, radians, in (0, pi)
  int width = 640;
  int height = 480;
  /// 0: perspective (pinhole). > 0: orthographic, the image height spans ortho_height metres
  /// (fov_y unused); rays are parallel to V's z and start on V's xy plane.
  double ortho_height = 0.0;

  /// Camera at eye_W looking at target_W with up_W roughly up in the image (it is
  /// orthogonalised; if parallel to the view direction another up is chosen). Throws Error when
  /// eye == target, fov_y is not in (0, pi) or the size is not positive.
  static Camera LookAt(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W, double fov_y,
                       int width, int height);
  /// Camera looking along view_dir_W (from the eye towards the box) at the centre of bounds_W, placed
  /// at the smallest distance that keeps all 8 box corners inside the image with `margin` (fraction
  /// of the half-size of the image) left free on each side. Throws Error for an empty box or a zero
  /// view direction.
  static Camera Fit(const Eigen::AlignedBox3d& bounds_W, const Vec3& view_dir_W, const Vec3& up_W,
                    int width, int height, double fov_y = 0.6, double margin = 0.08);

  /// Orthographic camera looking along view_dir_W at the centre of bounds_W, scaled so the box's
  /// projection fits with `margin` free on each side; the eye plane lies outside the box. Good for
  /// top views aligned with 2D maps (pixels per metre = height / ortho_height). Errors as Fit.
  static Camera FitOrthographic(const Eigen::AlignedBox3d& bounds_W, const Vec3& view_dir_W, const Vec3& up_W,
                                int width, int height, double margin = 0.08);

  bool Orthographic() const { return ortho_height > 0.0; }
  /// Focal length in pixels (same for x and y: square pixels); perspective only.
  double FocalPixels() const;
  Vec3 Eye() const { return X_WV.translation(); }
  /// Start in W of the ray through continuous pixel coordinates (px, py): the eye for perspective,
  /// a point on V's xy plane for orthographic cameras.
  Vec3 RayOrigin(double px, double py) const;
  /// Unit direction in W of the ray through continuous pixel coordinates (px, py).
  Vec3 RayDirection(double px, double py) const;
  /// Continuous pixel coordinates of p_W. Returns false (pixel untouched) when p_W is not in
  /// front of the camera (depth <= 0).
  bool Project(const Vec3& p_W, Eigen::Vector2d* pixel) const;
};

}  // namespace bigrasp::render
