// Demo picture for the render layer: writes render_demo.png (and a timing line) into the build dir.
//   build-render/tests/render/render_demo [out.png]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "render/colormap.h"
#include "render/draw2d.h"
#include "render/renderer.h"
#include "render/test_meshes.h"

using namespace bigrasp;
using namespace bigrasp::render;

namespace {

// Times RenderScene on a ~100k-triangle torus at 1024 x 768 for a few option sets.
void Bench() {
  Scene scene;
  const TriangleMesh torus = testing::MakeTorus(0.2, 0.07, 320, 160);
  scene.AddMesh(torus, Pose::Identity(), Vec3(0.8, 0.6, 0.3));
  const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0.3, 1.0, -0.8), Vec3(0, 0, 1), 1024, 768);
  struct Case {
    const char* name;
    int ss;
    bool shadows;
  } cases[] = {{"1 spp, no shadows", 1, false}, {"1 spp, shadows", 1, true}, {"2x2 spp, shadows", 2, true}};
  RenderScene(scene, cam);  // warm up (device creation)
  {
    Camera tiny = cam;
    tiny.width = 8;
    tiny.height = 6;
    const auto t0 = std::chrono::steady_clock::now();
    RenderScene(scene, tiny);
    std::printf("8x6 image (scene build dominated): %.1f ms\n",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  for (const auto& c : cases) {
    RenderOptions opt;
    opt.supersample = c.ss;
    opt.shadows = c.shadows;
    double best = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      RenderScene(scene, cam, opt);
      best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("torus %zu triangles, 1024x768, %s: %.1f ms (best of 3)\n", torus.NumTriangles(), c.name, best);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--bench") {
    Bench();
    return 0;
  }
  const std::string out = argc > 1 ? argv[1] : std::string(BIGRASP_BINARY_DIR) + "/render_demo.png";
  // View 1: a torus with "medial" spheres along its core coloured by radius, a box with approach
  // arrows, a translucent ellipsoid and a frame triad.
  Scene scene;
  const TriangleMesh torus = testing::MakeTorus(0.12, 0.045, 96, 48);
  scene.AddMesh(torus, Pose(Eigen::Translation3d(0.0, 0.0, 0.06)), Vec3(0.78, 0.78, 0.8), 0.35);
  const double rmin = 0.015, rmax = 0.04;
  for (int i = 0; i < 60; ++i) {
    const double u = 6.283185307179586 * i / 60;
    const double r = rmin + (rmax - rmin) * 0.5 * (1 + std::cos(2 * u));
    scene.AddSphere(Vec3(0.12 * std::cos(u), 0.12 * std::sin(u), 0.06), r,
                    ColorMapRedToBlue(Normalize(r, rmin, rmax)));
  }
  const Vec3 box_c(0.34, 0.0, 0.08);
  scene.AddMesh(testing::MakeBox(Vec3(0.06, 0.09, 0.08)), Pose(Eigen::Translation3d(box_c)), Vec3(0.95, 0.72, 0.35));
  for (int i = -2; i <= 2; ++i) {
    for (int j = 0; j <= 2; ++j) {
      const Vec3 target = box_c + Vec3(0.06, 0.035 * i, 0.03 + 0.04 * (j - 1));
      scene.AddArrow(target + Vec3(0.12, 0, 0), Vec3(-1, 0, 0), 0.115, 0.0035, Vec3(0.15, 0.45, 0.85));
      scene.AddSphere(target, 0.006, Vec3(0.85, 0.1, 0.1));
    }
  }
  Pose X_WE = Pose::Identity();
  X_WE.translation() = Vec3(0.0, 0.26, 0.12);
  X_WE.linear() = Eigen::AngleAxisd(0.6, Vec3(0.3, 0.5, 1.0).normalized()).toRotationMatrix();
  scene.AddEllipsoid(X_WE, Vec3(0.12, 0.06, 0.04), Vec3(0.2, 0.7, 0.4), 0.35);
  scene.AddFrame(Pose::Identity(), 0.08, 0.004);
  // Ground plate.
  scene.AddMesh(testing::MakeBox(Vec3(0.35, 0.3, 0.005)), Pose(Eigen::Translation3d(0.15, 0.05, -0.005)),
                Vec3(0.9, 0.9, 0.9));

  const Camera cam = Camera::Fit(scene.Bounds(), Vec3(-0.6, 1.0, -0.55), Vec3(0, 0, 1), 800, 600);
  auto t0 = std::chrono::steady_clock::now();
  Image view = RenderScene(scene, cam);
  auto t1 = std::chrono::steady_clock::now();
  DrawText(&view, 16, 14, "bigrasp render demo", Vec3(0.1, 0.1, 0.1), 3);
  DrawText(&view, 16, 44, "medial spheres, approach vectors, ellipsoid", Vec3(0.35, 0.35, 0.35), 2);
  DrawColorBar(&view, 740, 380, 18, 180, ColorMapRedToBlue, rmin, rmax, "r [m]");

  // View 2: a heat map (a smooth bump with a no-data hole) and its colour bar.
  const int nx = 60, ny = 45;
  std::vector<double> values(nx * ny);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x = (ix - 20.0) / 12.0, y = (iy - 25.0) / 10.0;
      values[ix + nx * iy] = (std::hypot(ix - 45.0, iy - 10.0) < 5) ? NAN : std::exp(-(x * x + y * y));
    }
  }
  Image heat = HeatMap(values, nx, ny, ColorMapHeat, 0.0, 1.0, 8);
  Image panel(800, 600);
  panel.Paste(heat, 60, 90);
  DrawRect(&panel, 59, 89, heat.width + 2, heat.height + 2, Vec3(0.2, 0.2, 0.2));
  DrawText(&panel, 16, 14, "reachability slice z = 0.8 m", Vec3(0.1, 0.1, 0.1), 3);
  DrawText(&panel, 60, 90 + heat.height + 10, "x ->", Vec3(0.2, 0.2, 0.2), 2);
  DrawColorBar(&panel, 580, 120, 18, 300, ColorMapHeat, 0.0, 1.0, "quality");
  DrawColorBar(&panel, 60, 490, 360, 16, ColorMapViridis, -1.0, 1.0, "viridis");
  DrawLine(&panel, 500, 480, 760, 560, Vec3(0.8, 0.1, 0.1), 3);
  DrawCircle(&panel, 700, 480, 20, Vec3(0.1, 0.4, 0.8), true);
  DrawCircle(&panel, 700, 480, 28, Vec3(0.1, 0.1, 0.1), false, 2);
  DrawText(&panel, 480, 440, "ABCXYZ abcxyz 0123456789 .,:;!?()[]+-*/=<>_%#", Vec3(0.1, 0.1, 0.1), 1);

  WritePng(Tile({view, panel}, 2, 6, Vec3(0.85, 0.85, 0.85)), out);
  std::printf("wrote %s; 3D view %dx%d rendered in %.1f ms\n", out.c_str(), cam.width, cam.height,
              std::chrono::duration<double, std::milli>(t1 - t0).count());
  return 0;
}
