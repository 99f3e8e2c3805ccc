#include "render/renderer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "render/draw2d.h"
#include "render/test_meshes.h"

namespace bigrasp::render {
namespace {

const Vec3 kBackground(1, 1, 1);
constexpr double kByte = 1.0 / 255.0;  // one quantisation step

bool IsBackground(const Image& im, int x, int y) { return (im.Get(x, y) - kBackground).norm() < 1e-12; }

// Ambient light only: a pixel is rgb * ambient * (0.8 + 0.2 n.up), no outlines (see RenderOptions).
RenderOptions AmbientOnly() {
  RenderOptions opt;
  opt.ambient = 1.0;
  opt.key_light = 0.0;
  opt.headlight = 0.0;
  opt.specular = 0.0;
  opt.outline = 0.0;
  opt.shadows = false;
  return opt;
}

TEST(RenderScene, SingleSphereCentreAndCorners) {
  Scene scene;
  const Vec3 rgb(0.8, 0.3, 0.1);
  scene.AddSphere(Vec3(0, 0, 0), 0.5, rgb);
  const Camera cam = Camera::LookAt(Vec3(0, 0, 3), Vec3(0, 0, 0), Vec3(0, 1, 0), 0.6, 101, 81);
  // Centre pixel: normal = view direction, perpendicular to the image's up.
  const Image flat = RenderScene(scene, cam, AmbientOnly());
  EXPECT_NEAR((flat.Get(50, 40) - 0.8 * rgb).norm(), 0.0, 2 * kByte);
  // Default lighting: sphere-coloured (same channel order, brighter than ambient alone).
  const Image lit = RenderScene(scene, cam);
  const Vec3 c = lit.Get(50, 40);
  EXPECT_GT(c.x(), c.y());
  EXPECT_GT(c.y(), c.z());
  EXPECT_FALSE(IsBackground(lit, 50, 40));
  for (const Image* im : {&flat, &lit}) {
    EXPECT_TRUE(IsBackground(*im, 0, 0));
    EXPECT_TRUE(IsBackground(*im, 100, 0));
    EXPECT_TRUE(IsBackground(*im, 0, 80));
    EXPECT_TRUE(IsBackground(*im, 100, 80));
  }
  // The sphere's silhouette radius in pixels: f * r / sqrt(d^2 - r^2).
  const double radius_px = cam.FocalPixels() * 0.5 / std::sqrt(9.0 - 0.25);
  EXPECT_FALSE(IsBackground(flat, 50 + static_cast<int>(radius_px - 1.5), 40));
  EXPECT_TRUE(IsBackground(flat, 50 + static_cast<int>(radius_px + 1.5), 40));
}

TEST(RenderScene, BoxCoversItsProjectedRectangle) {
  Scene scene;
  const Vec3 h(0.3, 0.2, 0.1);
  Pose X_WM = Pose::Identity();
  X_WM.translation() = Vec3(0.05, -0.03, 0.0);
  scene.AddMesh(testing::MakeBox(h), X_WM, Vec3(0.2, 0.5, 0.9));
  const Camera cam = Camera::LookAt(Vec3(0.1, 0.0, 2.0), Vec3(0.1, 0.0, 0.0), Vec3(0, 1, 0), 0.7, 200, 150);
  RenderOptions opt;
  opt.supersample = 1;
  const Image im = RenderScene(scene, cam, opt);
  // Expected: the bounding rectangle of the 8 projected corners (the near face).
  Eigen::AlignedBox2d expected;
  for (int i = 0; i < 8; ++i) {
    Eigen::Vector2d px;
    const Vec3 corner = X_WM * Eigen::AlignedBox3d(-h, h).corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    ASSERT_TRUE(cam.Project(corner, &px));
    expected.extend(px);
  }
  Eigen::AlignedBox2d covered;
  int count = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      if (IsBackground(im, x, y)) continue;
      covered.extend(Eigen::Vector2d(x, y));
      covered.extend(Eigen::Vector2d(x + 1, y + 1));
      ++count;
    }
  }
  constexpr double kPixelTol = 1.0;  // pixel-centre sampling rounds each edge by up to half a pixel
  EXPECT_NEAR(covered.min().x(), expected.min().x(), kPixelTol);
  EXPECT_NEAR(covered.min().y(), expected.min().y(), kPixelTol);
  EXPECT_NEAR(covered.max().x(), expected.max().x(), kPixelTol);
  EXPECT_NEAR(covered.max().y(), expected.max().y(), kPixelTol);
  EXPECT_NEAR(count, expected.volume(), expected.sizes().sum() + 4);  // within a pixel ring
}

TEST(RenderScene, OrthographicTopViewShowsTheBoxFootprint) {
  // Seen straight down, an orthographic camera maps the box's xy footprint to an exact rectangle.
  Scene scene;
  const Vec3 h(0.3, 0.2, 0.1);
  scene.AddMesh(testing::MakeBox(h), Pose::Identity(), Vec3(0.2, 0.5, 0.9));
  const Eigen::AlignedBox3d view(Vec3(-0.5, -0.5, -0.1), Vec3(0.5, 0.5, 0.1));
  const Camera cam = Camera::FitOrthographic(view, Vec3(0, 0, -1), Vec3(0, 1, 0), 100, 100, 0.0);
  ASSERT_NEAR(cam.ortho_height, 1.0, 1e-12);  // 100 pixels per metre
  RenderOptions opt;
  opt.supersample = 1;
  const Image im = RenderScene(scene, cam, opt);
  int count = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const bool inside = std::abs(x + 0.5 - 50) < 30 && std::abs(y + 0.5 - 50) < 20;
      EXPECT_EQ(!IsBackground(im, x, y), inside) << x << ", " << y;
      count += !IsBackground(im, x, y);
    }
  }
  EXPECT_EQ(count, 60 * 40);
}

Scene BusyScene() {
  Scene scene;
  scene.AddMesh(testing::MakeTorus(0.3, 0.1, 48, 24), Pose::Identity(), Vec3(0.7, 0.7, 0.7), 0.5);
  scene.AddMesh(testing::MakeBox(Vec3(0.6, 0.6, 0.02)), Pose(Eigen::Translation3d(0, 0, -0.15)), Vec3(0.9, 0.9, 0.9));
  Rng rng(11);
  for (int i = 0; i < 300; ++i) {
    const double a = rng.Uniform(0, 2 * M_PI);
    scene.AddSphere(Vec3(0.3 * std::cos(a), 0.3 * std::sin(a), 0), rng.Uniform(0.01, 0.08),
                    ColorMapRedToBlue(rng.Uniform()));
  }
  for (int i = 0; i < 50; ++i) {
    const Vec3 a(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), 0.2);
    scene.AddArrow(a, Vec3(0, 0, -1), 0.2, 0.005, Vec3(0.1, 0.4, 0.8));
  }
  scene.AddEllipsoid(Pose(Eigen::Translation3d(0.2, 0.2, 0.3)), Vec3(0.2, 0.1, 0.05), Vec3(0.2, 0.8, 0.3), 0.3);
  return scene;
}

TEST(RenderScene, DeterministicAcrossRunsAndThreadCounts) {
  const Scene scene = BusyScene();
  const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0.4, 1.0, -0.7), Vec3(0, 0, 1), 160, 120);
  const Image a = RenderScene(scene, cam);
  const Image b = RenderScene(scene, cam);
  EXPECT_EQ(a.rgb, b.rgb);
  Image one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = RenderScene(scene, cam);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = RenderScene(scene, cam);
  }
  EXPECT_EQ(one.rgb, a.rgb);
  EXPECT_EQ(two.rgb, a.rgb);
  // A SceneRenderer built once gives the same pictures for several views.
  const SceneRenderer renderer(scene);
  EXPECT_EQ(renderer.Render(cam).rgb, a.rgb);
  const Camera other = Camera::Fit(scene.Bounds(), Vec3(-1, 0.2, -0.3), Vec3(0, 0, 1), 90, 70);
  EXPECT_EQ(renderer.Render(other).rgb, RenderScene(scene, other).rgb);
  RenderOptions full;
  full.adaptive = false;
  const Image full_ss = renderer.Render(cam, full);
  double diff = 0.0;  // adaptive supersampling only skips work where the pixel looks flat
  for (size_t i = 0; i < a.rgb.size(); ++i) diff += std::abs(int(a.rgb[i]) - int(full_ss.rgb[i]));
  EXPECT_LT(diff / a.rgb.size(), 2.0);
}

TEST(RenderScene, TranslucentMeshBlendsWithWhatIsBehind) {
  const Camera cam = Camera::LookAt(Vec3(0, 0, 3), Vec3(0, 0, 0), Vec3(0, 1, 0), 0.6, 41, 41);
  Scene behind;
  behind.AddSphere(Vec3(0, 0, -0.5), 0.3, Vec3(1, 0, 0));
  Scene both = behind;
  Scene opaque = behind;
  both.AddMesh(testing::MakeBox(Vec3(0.5, 0.5, 0.05)), Pose(Eigen::Translation3d(0, 0, 0.5)), Vec3(0, 0, 1), 0.4);
  opaque.AddMesh(testing::MakeBox(Vec3(0.5, 0.5, 0.05)), Pose(Eigen::Translation3d(0, 0, 0.5)), Vec3(0, 0, 1));
  const RenderOptions opt = AmbientOnly();
  const Vec3 red = RenderScene(behind, cam, opt).Get(20, 20);
  const Vec3 blue = RenderScene(opaque, cam, opt).Get(20, 20);
  const Vec3 mix = RenderScene(both, cam, opt).Get(20, 20);
  EXPECT_GT(mix.x(), 0.1);  // the red sphere shows through
  EXPECT_GT(mix.z(), 0.1);  // tinted by the blue plate
  EXPECT_LT(mix.x(), red.x());
  EXPECT_LT(mix.z(), blue.z());
}

TEST(RenderScene, ShadowsDarkenTheGround) {
  Scene scene;
  scene.AddMesh(testing::MakeBox(Vec3(1, 1, 0.01)), Pose::Identity(), Vec3(0.9, 0.9, 0.9));
  scene.AddSphere(Vec3(0, 0, 0.3), 0.2, Vec3(0.9, 0.2, 0.2));
  const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0, 0.8, -1), Vec3(0, 0, 1), 80, 60);
  RenderOptions with, without;
  with.shadows = true;
  without.shadows = false;
  const Image a = RenderScene(scene, cam, with), b = RenderScene(scene, cam, without);
  double sum_a = 0, sum_b = 0;
  int darker = 0;
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      sum_a += a.Get(x, y).sum();
      sum_b += b.Get(x, y).sum();
      darker += a.Get(x, y).sum() < b.Get(x, y).sum() - 0.1;
      EXPECT_LE(a.Get(x, y).sum(), b.Get(x, y).sum() + 3 * kByte);
    }
  }
  EXPECT_LT(sum_a, sum_b);
  EXPECT_GT(darker, 20);  // a visible shadow
}

TEST(RenderScene, ManySpheresAndCylinders) {
  Scene scene;
  Rng rng(5);
  for (int i = 0; i < 100000; ++i) {
    scene.AddSphere(Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)), 0.01,
                    ColorMapJet(rng.Uniform()));
  }
  for (int i = 0; i < 2000; ++i) {
    const Vec3 a(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    scene.AddCylinder(a, a + 0.1 * Vec3(rng.Normal(), rng.Normal(), rng.Normal()), 0.003, Vec3(0.2, 0.2, 0.2));
  }
  const Camera cam = Camera::Fit(scene.Bounds(), Vec3(1, 1, -1), Vec3(0, 0, 1), 120, 90);
  RenderOptions opt;
  opt.supersample = 1;
  const Image im = RenderScene(scene, cam, opt);
  int covered = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) covered += !IsBackground(im, x, y);
  }
  // The cube's projected hexagon covers about 30% of the image and the cloud is dense (about 4.5
  // spheres along each ray through it).
  EXPECT_GT(covered, im.width * im.height / 5);
}

TEST(RenderScene, SphereAndCylinderHitsMatchBruteForce) {
  Scene scene;
  Rng rng(9);
  std::vector<Vec3> centres;
  for (int i = 0; i < 400; ++i) {
    centres.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    scene.AddSphere(centres.back(), 0.04, Vec3(0.5, 0.5, 0.5));
  }
  const Vec3 a(-1, -1, 0.5), b(1, 1, -0.5);
  scene.AddCylinder(a, b, 0.03, Vec3(0.2, 0.2, 0.2));
  const Camera cam = Camera::LookAt(Vec3(0.3, -4, 1), Vec3(0, 0, 0), Vec3(0, 0, 1), 0.7, 64, 48);
  RenderOptions opt = AmbientOnly();
  opt.supersample = 1;
  const Image im = RenderScene(scene, cam, opt);
  int mismatches = 0, hits = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const Vec3 o = cam.Eye(), d = cam.RayDirection(x + 0.5, y + 0.5);
      bool hit = false;
      for (const Vec3& c : centres) hit |= ((c - o) - (c - o).dot(d) * d).norm() < 0.04;
      // Ray vs segment distance (the segment is in front of the eye).
      // dist^2(Q(s), ray line) is convex in s, so clamping the line-line optimum gives the segment's.
      const Vec3 u = (b - a).normalized();
      const Vec3 w0 = o - a;
      const double bu = d.dot(u);
      const double s_line = (u.dot(w0) - bu * d.dot(w0)) / (1.0 - bu * bu);
      const double s = std::clamp(s_line, 0.0, (b - a).norm());
      const Vec3 q = a + s * u;
      hit |= ((q - o) - (q - o).dot(d) * d).norm() < 0.03;
      hits += hit;
      mismatches += hit == IsBackground(im, x, y);
    }
  }
  EXPECT_GT(hits, 200);
  EXPECT_LE(mismatches, 3);  // only rays grazing a silhouette within float precision
}

TEST(RenderScene, EmptySceneAndBadOptions) {
  const Camera cam = Camera::LookAt(Vec3(0, 0, 1), Vec3(0, 0, 0), Vec3(0, 1, 0), 0.6, 8, 6);
  RenderOptions grey;
  grey.background = Vec3(0.9, 0.9, 0.9);
  const Image im = RenderScene(Scene(), cam, grey);
  EXPECT_EQ(im.width, 8);
  EXPECT_NEAR((im.Get(3, 3) - grey.background).norm(), 0.0, kByte);
  RenderOptions bad;
  bad.supersample = 0;
  EXPECT_THROW(RenderScene(Scene(), cam, bad), Error);
  Camera zero = cam;
  zero.width = 0;
  EXPECT_THROW(RenderScene(Scene(), zero), Error);
}

}  // namespace
}  // namespace bigrasp::render
