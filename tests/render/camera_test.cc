#include "render/camera.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"

namespace bigrasp::render {
namespace {

constexpr double kTol = 1e-9;

TEST(Camera, LookAtAxesAndProjection) {
  // Looking along +x with z up: image right is -y, image down is -z.
  const Camera cam = Camera::LookAt(Vec3(-2, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 1), 0.8, 640, 480);
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.Project(Vec3(0, 0, 0), &px));
  EXPECT_NEAR(px.x(), 320.0, kTol);
  EXPECT_NEAR(px.y(), 240.0, kTol);
  ASSERT_TRUE(cam.Project(Vec3(0, -0.1, 0), &px));
  EXPECT_GT(px.x(), 320.0);
  ASSERT_TRUE(cam.Project(Vec3(0, 0, 0.1), &px));
  EXPECT_LT(px.y(), 240.0);
  EXPECT_FALSE(cam.Project(Vec3(-3, 0, 0), &px));  // behind the eye
  // Vertical field of view: a point at the top edge.
  ASSERT_TRUE(cam.Project(Vec3(0, 0, 2.0 * std::tan(0.4)), &px));
  EXPECT_NEAR(px.y(), 0.0, 1e-6);
}

TEST(Camera, RayDirectionInvertsProject) {
  const Camera cam = Camera::LookAt(Vec3(1, 2, 3), Vec3(0.1, -0.2, 0.3), Vec3(0, 0, 1), 0.6, 320, 200);
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.Project(p, &px));
    const Vec3 d = cam.RayDirection(px.x(), px.y());
    EXPECT_NEAR(d.dot((p - cam.Eye()).normalized()), 1.0, 1e-12);
  }
}

TEST(Camera, FitKeepsEveryCornerInsideTightly) {
  const Eigen::AlignedBox3d box(Vec3(-0.2, 0.1, 0.0), Vec3(0.5, 0.3, 0.9));
  const double margin = 0.1;
  for (const Vec3& view : {Vec3(1, 0, 0), Vec3(0.3, 1.0, -0.6), Vec3(0, 0, -1)}) {
    const Camera cam = Camera::Fit(box, view, Vec3(0, 0, 1), 400, 300, 0.7, margin);
    double worst = 0.0;  // largest normalised distance from the centre (1 = image edge)
    for (int i = 0; i < 8; ++i) {
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.Project(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)), &px));
      worst = std::max({worst, std::abs(px.x() - 200.0) / 200.0, std::abs(px.y() - 150.0) / 150.0});
    }
    EXPECT_NEAR(worst, 1.0 - margin, 1e-9) << view.transpose();
    EXPECT_GT(cam.RayDirection(200, 150).dot(view.normalized()), 1.0 - 1e-12);
  }
}

TEST(Camera, OrthographicFitAndProjection) {
  const Eigen::AlignedBox3d box(Vec3(-0.2, 0.1, 0.0), Vec3(0.6, 0.3, 0.9));
  const Camera cam = Camera::FitOrthographic(box, Vec3(0, 0, -1), Vec3(0, 1, 0), 400, 300, 0.1);
  ASSERT_TRUE(cam.Orthographic());
  double worst = 0.0;
  for (int i = 0; i < 8; ++i) {
    Eigen::Vector2d px;
    const Vec3 q = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    ASSERT_TRUE(cam.Project(q, &px));
    worst = std::max({worst, std::abs(px.x() - 200.0) / 200.0, std::abs(px.y() - 150.0) / 150.0});
    // The ray through the projection passes through the point.
    const Vec3 o = cam.RayOrigin(px.x(), px.y()), d = cam.RayDirection(px.x(), px.y());
    EXPECT_NEAR(((q - o) - (q - o).dot(d) * d).norm(), 0.0, 1e-12);
    EXPECT_GT((q - o).dot(d), 0.0);
  }
  EXPECT_NEAR(worst, 0.9, 1e-9);
}

TEST(Camera, BadInputIsAnError) {
  EXPECT_THROW(Camera::LookAt(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(0, 0, 1), 0.5, 10, 10), Error);
  EXPECT_THROW(Camera::LookAt(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 4.0, 10, 10), Error);
  EXPECT_THROW(Camera::LookAt(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 0.5, 0, 10), Error);
  EXPECT_THROW(Camera::Fit(Eigen::AlignedBox3d(), Vec3(1, 0, 0), Vec3(0, 0, 1), 10, 10), Error);
  // Up parallel to the view direction still gives a valid camera.
  const Camera cam = Camera::LookAt(Vec3(0, 0, 2), Vec3(0, 0, 0), Vec3(0, 0, 1), 0.5, 10, 10);
  EXPECT_NEAR((cam.X_WV.linear().transpose() * cam.X_WV.linear() - Mat3::Identity()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace bigrasp::render
