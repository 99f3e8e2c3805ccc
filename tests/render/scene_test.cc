#include "render/scene.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "render/test_meshes.h"

namespace bigrasp::render {
namespace {

TEST(Scene, BoundsCoverEveryPrimitive) {
  Scene scene;
  EXPECT_TRUE(scene.Empty());
  EXPECT_TRUE(scene.Bounds().isEmpty());
  scene.AddSphere(Vec3(1, 0, 0), 0.5, Vec3(1, 0, 0));
  scene.AddCylinder(Vec3(0, -2, 0), Vec3(0, 0, 3), 0.1, Vec3(0, 1, 0));
  Pose X_WM = Pose::Identity();
  X_WM.translation() = Vec3(0, 0, -1);
  scene.AddMesh(testing::MakeBox(Vec3(0.2, 0.2, 0.2)), X_WM, Vec3(0, 0, 1));
  const Eigen::AlignedBox3d b = scene.Bounds();
  EXPECT_NEAR((b.min() - Vec3(-0.2, -2.1, -1.2)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((b.max() - Vec3(1.5, 0.5, 3.1)).norm(), 0.0, 1e-6);
  EXPECT_EQ(scene.spheres().size(), 4u);
  EXPECT_EQ(scene.cylinders().size(), 8u);
}

TEST(Scene, BoxKeepsFlatNormalsTorusGetsSmoothOnes) {
  Scene scene;
  const TriangleMesh box = testing::MakeBox(Vec3(1, 2, 3));
  Pose X_WM = Pose::Identity();
  X_WM.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  scene.AddMesh(box, X_WM, Vec3(1, 1, 1));
  const SceneMesh& m = scene.meshes()[0];
  for (size_t t = 0; t < box.NumTriangles(); ++t) {
    const Vec3 face_W = X_WM.linear() * box.FaceNormalScaled(t).normalized();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((m.corner_normals_W[3 * t + k].cast<double>() - face_W).norm(), 0, 1e-6);
  }
  // Torus: averaged corner normals approximate the analytic normal far better than face normals.
  const double R = 1.0, r = 0.3;
  const TriangleMesh torus = testing::MakeTorus(R, r, 64, 32);
  scene.AddMesh(torus, Pose::Identity(), Vec3(1, 1, 1));
  const SceneMesh& mt = scene.meshes()[1];
  double worst = 0.0;
  for (size_t t = 0; t < torus.NumTriangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = torus.Corner(t, k);
      const Vec3 core = R * Vec3(p.x(), p.y(), 0).normalized();
      const Vec3 analytic = (p - core).normalized();
      worst = std::max(worst, (mt.corner_normals_W[3 * t + k].cast<double>() - analytic).norm());
    }
  }
  EXPECT_LT(worst, 0.05);
}

TEST(Scene, EllipsoidVerticesLieOnTheEllipsoid) {
  Scene scene;
  Pose X_WE = Pose::Identity();
  X_WE.linear() = Eigen::AngleAxisd(1.1, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  X_WE.translation() = Vec3(0.5, -0.2, 0.1);
  const Vec3 radii(0.3, 0.2, 0.1);
  scene.AddEllipsoid(X_WE, radii, Vec3(0, 1, 0), 0.4);
  const SceneMesh& m = scene.meshes().at(0);
  EXPECT_DOUBLE_EQ(m.opacity, 0.4);
  for (const auto& v : m.vertices_W) {
    const Vec3 p_E = X_WE.inverse() * v.cast<double>();
    EXPECT_NEAR(p_E.cwiseQuotient(radii).norm(), 1.0, 1e-5);
  }
}

TEST(Scene, ArrowEndsAtItsTip) {
  Scene scene;
  scene.AddArrow(Vec3(1, 1, 1), Vec3(0, 0, 2), 0.5, 0.01, Vec3(1, 0, 0));
  const Eigen::AlignedBox3d b = scene.Bounds();
  EXPECT_NEAR(b.max().z(), 1.5, 1e-6);
  EXPECT_NEAR(b.min().z(), 1.0 - 0.01, 1e-6);  // rounded shaft end
  EXPECT_NEAR(b.max().x(), 1.0 + 0.025, 1e-6);  // head radius 2.5 * radius
}

TEST(Scene, BadInputIsAnError) {
  Scene scene;
  EXPECT_THROW(scene.AddSphere(Vec3::Zero(), 0.0, Vec3::Ones()), Error);
  EXPECT_THROW(scene.AddCylinder(Vec3::Zero(), Vec3::Ones(), -1.0, Vec3::Ones()), Error);
  EXPECT_THROW(scene.AddArrow(Vec3::Zero(), Vec3::Zero(), 1.0, 0.1, Vec3::Ones()), Error);
  EXPECT_THROW(scene.AddEllipsoid(Pose::Identity(), Vec3(1, 0, 1), Vec3::Ones()), Error);
  TriangleMesh box = testing::MakeBox(Vec3::Ones());
  EXPECT_THROW(scene.AddMesh(box, Pose::Identity(), Vec3::Ones(), 0.0), Error);
  EXPECT_THROW(scene.AddMeshColored(box, Pose::Identity(), {Vec3::Ones()}), Error);
  box.triangles.emplace_back(0, 1, 8);
  try {
    scene.AddMesh(box, Pose::Identity(), Vec3::Ones());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'box': vertex index 8"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bigrasp::render
