// Demo picture for the render layer: writes render_demo.png (and a timing line) into the build dir.
//   build-render/tests/render/render_demo [out.png]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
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
    bool adaptive;
  } cases[] = {{"1 spp, no shadows", 1, false, true},
               {"1 spp, shadows", 1, true, true},
               {"2x2 adaptive, shadows (default)", 2, true, true},
               {"2x2 full, shadows", 2, true, false}};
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
    opt.adaptive = c.adaptive;
    double best = 1e9, best_cpu = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      RenderScene(scene, cam, opt);
      best_cpu = std::min(best_cpu, 1000.0 * (std::clock() - c0) / CLOCKS_PER_SEC);
      best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("torus %zu triangles, 1024x768, %s: wall %.1f ms, cpu %.1f ms (best of 3)\n", torus.NumTriangles(),
                c.name, best, best_cpu);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--bench") {
    Bench();
    return 0;
  }
  const std::string out = argc > 1 ? argv[1] : std::string(BIGRASP_BINARY_DIR) + "/render_demo.png";
  const int W = 600, H = 450;
  const Vec3 ink(0.1, 0.1, 0.1), grey_ink(0.4, 0.4, 0.4);
  auto title = [&](Image* im, const std::string& big, const std::string& small) {
    DrawText(im, 14, 12, big, ink, 2);
    DrawText(im, 14, 34, small, grey_ink, 1);
  };
  // A light ground plate under everything added so far, a little larger than the content.
  auto add_plate = [](Scene* scene) {
    const Eigen::AlignedBox3d b = scene->Bounds();
    const Vec3 size = b.sizes();
    const double margin = 0.3 * std::max(size.x(), size.y());
    const Vec3 half(0.5 * size.x() + margin, 0.5 * size.y() + margin, 0.003);
    scene->AddMesh(testing::MakeBox(half),
                   Pose(Eigen::Translation3d(b.center().x(), b.center().y(), b.min().z() - half.z())),
                   Vec3(0.92, 0.92, 0.92));
  };
  double ms_a = 0.0;

  // A: medial spheres coloured by radius (Fig. 3 style) inside a translucent torus.
  Image a;
  {
    Scene scene;
    scene.AddMesh(testing::MakeTorus(0.12, 0.045, 96, 48), Pose(Eigen::Translation3d(0, 0, 0.05)),
                  Vec3(0.8, 0.8, 0.82), 0.3);
    const double rmin = 0.012, rmax = 0.04;
    for (int i = 0; i < 90; ++i) {
      const double u = 6.283185307179586 * i / 90;
      const double r = rmin + (rmax - rmin) * 0.5 * (1 + std::cos(2 * u));
      scene.AddSphere(Vec3(0.12 * std::cos(u), 0.12 * std::sin(u), 0.05), r, ColorMapRedToBlue(Normalize(r, rmin, rmax)));
    }
    add_plate(&scene);
    const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0.5, 1.0, -0.8), Vec3(0, 0, 1), W, H, 0.6, 0.12);
    const auto t0 = std::chrono::steady_clock::now();
    a = RenderScene(scene, cam);
    ms_a = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    title(&a, "medial spheres", "radius: red small .. blue large");
    DrawColorBar(&a, W - 90, H - 200, 16, 160, ColorMapRedToBlue, rmin, rmax, "r [m]", 1);
  }

  // B: grasp candidates on a real object: approach vectors along inward normals, coloured by score.
  Image b;
  TriangleMesh bottle =
      testing::LoadObjForDemo(std::string(BIGRASP_SHARED_DATA) + "/objects/ycb_006_mustard_bottle.obj");
  if (bottle.NumTriangles() == 0) bottle = testing::MakeTorus(0.05, 0.02, 48, 24);
  const Eigen::AlignedBox3d bb = bottle.Bounds();
  const Pose X_WO(Eigen::Translation3d(Vec3(0, 0, 0) - Vec3(bb.center().x(), bb.center().y(), bb.min().z())));
  {
    Scene scene;
    scene.AddMesh(bottle, X_WO, Vec3(0.93, 0.78, 0.2));
    std::vector<Vec3> normal(bottle.vertices.size(), Vec3::Zero());
    for (size_t t = 0; t < bottle.NumTriangles(); ++t) {
      for (int k = 0; k < 3; ++k) normal[bottle.triangles[t][k]] += bottle.FaceNormalScaled(t);
    }
    for (size_t i = 0; i < bottle.vertices.size(); i += 97) {
      const Vec3 n = normal[i].normalized();
      const Vec3 p = X_WO * bottle.vertices[i];
      const double score = 0.5 + 0.5 * std::sin(9.0 * p.z() + 3.0 * p.x());
      scene.AddCylinder(p + 0.06 * n, p + 0.004 * n, 0.0012, ColorMapJet(score));
      scene.AddSphere(p + 0.06 * n, 0.0025, ColorMapJet(score));
    }
    add_plate(&scene);
    const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0.6, 1.0, -0.5), Vec3(0, 0, 1), W, H, 0.6, 0.1);
    b = RenderScene(scene, cam);
    title(&b, "grasp candidates", "approach vectors, coloured by score");
    DrawColorBar(&b, W - 90, H - 200, 16, 160, ColorMapJet, 0.0, 1.0, "score", 1);
  }

  // C: a parallel gripper posed on a box, contact points and contact normals, TCP frame.
  Image c;
  {
    Scene scene;
    const Vec3 box_half(0.05, 0.07, 0.09);
    scene.AddMesh(testing::MakeBox(box_half), Pose(Eigen::Translation3d(0, 0, box_half.z())), Vec3(0.75, 0.55, 0.35));
    // Grasp frame G: z approach (down, into the object), y the finger closing axis.
    Pose X_WG = Pose::Identity();
    X_WG.translation() = Vec3(0, 0, 2 * box_half.z() - 0.03);
    X_WG.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;  // x = world y, y = world x, z = -world z
    const Vec3 hand_rgb(0.55, 0.6, 0.68);
    auto part = [&](const Vec3& half, const Vec3& p_G) {
      scene.AddMesh(testing::MakeBox(half), X_WG * Pose(Eigen::Translation3d(p_G)), hand_rgb, 0.45);
    };
    const double gap = box_half.x() + 0.006;
    part(Vec3(0.02, 0.075, 0.015), Vec3(0, 0, -0.075));                 // palm
    part(Vec3(0.012, 0.006, 0.035), Vec3(0, gap, -0.03));              // finger +y
    part(Vec3(0.012, 0.006, 0.035), Vec3(0, -gap, -0.03));             // finger -y
    scene.AddCylinder(X_WG * Vec3(0, 0, -0.09), X_WG * Vec3(0, 0, -0.16), 0.012, hand_rgb);  // wrist
    for (double side : {1.0, -1.0}) {
      const Vec3 contact = X_WG * Vec3(0, side * box_half.x(), -0.01);
      scene.AddSphere(contact, 0.006, Vec3(0.9, 0.1, 0.1));
      // Contact normal: the object's outward surface normal, drawn through the translucent finger.
      scene.AddArrow(contact, X_WG.linear() * Vec3(0, side, 0), 0.045, 0.002, Vec3(0.9, 0.1, 0.1));
    }
    scene.AddFrame(X_WG, 0.05, 0.002);
    add_plate(&scene);
    const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0.35, 1.0, -0.5), Vec3(0, 0, 1), W, H, 0.6, 0.1);
    c = RenderScene(scene, cam);
    title(&c, "hand on object", "contact points and normals, TCP frame");
  }

  // D: manipulability clusters as translucent ellipsoids with their centres.
  Image d;
  {
    Scene scene;
    for (int k = 0; k < 4; ++k) {
      Pose X_WE = Pose::Identity();
      X_WE.translation() = Vec3(0.25 * (k % 2), 0.25 * (k / 2), 0.12 + 0.03 * k);
      X_WE.linear() = Eigen::AngleAxisd(0.5 + 0.7 * k, Vec3(0.2 * k, 0.5, 1.0).normalized()).toRotationMatrix();
      scene.AddEllipsoid(X_WE, Vec3(0.11, 0.06 + 0.01 * k, 0.035), CategoryColor(k), 0.35);
      scene.AddSphere(X_WE.translation(), 0.008, CategoryColor(k) * 0.6);
      scene.AddFrame(X_WE, 0.06, 0.0015);
    }
    add_plate(&scene);
    const Camera cam = Camera::Fit(scene.Bounds(), Vec3(0.5, 1.0, -0.7), Vec3(0, 0, 1), W, H, 0.6, 0.1);
    d = RenderScene(scene, cam);
    title(&d, "manipulability clusters", "translucent ellipsoids, category colours");
  }

  // E: a heat map (reachability-like slice with a no-data hole), axes and a colour bar.
  Image e(W, H);
  {
    const int nx = 70, ny = 50;
    std::vector<double> values(nx * ny);
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const double x = (ix - 25.0) / 14.0, y = (iy - 28.0) / 11.0;
        values[ix + nx * iy] = (std::hypot(ix - 52.0, iy - 12.0) < 6) ? NAN : std::exp(-(x * x + y * y));
      }
    }
    const Image heat = HeatMap(values, nx, ny, ColorMapHeat, 0.0, 1.0, 6);
    const int hx = 60, hy = 70;
    e.Paste(heat, hx, hy);
    DrawRect(&e, hx - 1, hy - 1, heat.width + 2, heat.height + 2, ink);
    title(&e, "reachability slice z = 0.8 m", "cells with no data in grey");
    DrawText(&e, hx + heat.width / 2 - 10, hy + heat.height + 10, "x [m]", ink, 1);
    DrawText(&e, hx - 40, hy + heat.height / 2, "y [m]", ink, 1);
    DrawColorBar(&e, hx + heat.width + 24, hy + 20, 16, heat.height - 40, ColorMapHeat, 0.0, 1.0, "quality", 1);
    DrawCircle(&e, hx + 25 * 6, hy + (ny - 28) * 6, 5, Vec3(0.2, 0.8, 1.0));
    DrawLine(&e, hx + 25 * 6, hy + (ny - 28) * 6, hx + 25 * 6 + 40, hy + (ny - 28) * 6 - 25, Vec3(0.2, 0.8, 1.0), 2);
  }

  // F: the 2D toolbox: font, lines, circles, colour bars.
  Image f(W, H);
  {
    title(&f, "2D drawing", "5x7 font, antialiased lines and circles");
    DrawText(&f, 20, 70, "ABCDEFGHIJKLMNOPQRSTUVWXYZ\nabcdefghijklmnopqrstuvwxyz\n0123456789 .,:;!?'\"()[]{}<>+-*/=_%#@&|~^$",
             ink, 2);
    DrawColorBar(&f, 30, 200, 240, 14, ColorMapViridis, -1.0, 1.0, "viridis", 1);
    DrawColorBar(&f, 320, 200, 240, 14, ColorMapGrey, 0.0, 255.0, "grey", 1);
    for (int k = 0; k < 10; ++k) {
      DrawLine(&f, 40 + 50 * k, 400, 60 + 50 * k, 280, CategoryColor(k), 0.5 + 0.5 * k);
      DrawCircle(&f, 50 + 50 * k, 420, 4 + k, CategoryColor(k), k % 2 == 0, 1.5);
    }
  }

  WritePng(Tile({a, b, c, d, e, f}, 3, 4, Vec3(0.8, 0.8, 0.8)), out);
  if (argc > 2) {  // also each panel: <prefix>_a.png ...
    const std::vector<Image> panels = {a, b, c, d, e, f};
    for (size_t i = 0; i < panels.size(); ++i) WritePng(panels[i], std::string(argv[2]) + "_" + char('a' + i) + ".png");
  }
  std::printf("wrote %s; panel A (%dx%d) rendered in %.1f ms\n", out.c_str(), W, H, ms_a);
  return 0;
}
