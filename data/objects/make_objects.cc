// Generator of the bundled objects in data/objects/ (metres, object frame O: z up, resting on z = 0).
// Usage: build/bigrasp_make_objects OUTPUT_DIR   (the committed .obj files were written by it).
// Every part is a watertight, outward primitive from geometry/primitives.h; parts of one object may
// overlap (like the tubes of a real bicycle frame), so the union is closed but the mesh has several parts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"

using namespace bigrasp;

namespace {

Pose Placed(const Vec3& p, const Mat3& R = Mat3::Identity()) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

// A large vase (the paper's first case): 0.55 m tall surface of revolution with a belly and a neck.
TriangleMesh Vase() {
  // Control points (radius, z) of the outline, smoothed with a Catmull-Rom spline.
  const std::vector<Eigen::Vector2d> c = {{0.090, 0.00}, {0.125, 0.05}, {0.152, 0.12}, {0.160, 0.20}, {0.146, 0.28},
                                          {0.105, 0.34}, {0.062, 0.39}, {0.043, 0.43}, {0.042, 0.47}, {0.050, 0.52},
                                          {0.062, 0.55}};
  std::vector<Eigen::Vector2d> profile;
  const int steps = 6;
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    const Eigen::Vector2d p0 = c[i == 0 ? 0 : i - 1], p1 = c[i], p2 = c[i + 1], p3 = c[std::min(i + 2, c.size() - 1)];
    for (int k = 0; k < steps; ++k) {
      const double t = static_cast<double>(k) / steps, t2 = t * t, t3 = t2 * t;
      profile.push_back(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                               (-p0 + 3 * p1 - 3 * p2 + p3) * t3));
    }
  }
  profile.push_back(c.back());
  TriangleMesh m = MakeRevolution(profile, 64);
  m.source = "vase (bigrasp generator)";
  return m;
}

// A bicycle-like object (the paper's second case): tube frame, handlebar, saddle, two ring wheels.
TriangleMesh Bicycle() {
  TriangleMesh m;
  const double tube = 0.018;
  const Vec3 rear(-0.52, 0, 0.352), front(0.52, 0, 0.352), bb(0.0, 0, 0.30), seat(-0.12, 0, 0.74),
      head_top(0.40, 0, 0.76), head_bottom(0.44, 0, 0.60);
  const Vec3 ends[][2] = {{bb, seat},           {seat, head_top},    {bb, head_bottom}, {head_bottom, head_top},
                          {head_bottom, front}, {seat, rear},        {bb, rear},        {head_top, Vec3(0.39, 0, 0.86)},
                          {seat, Vec3(-0.14, 0, 0.84)}};
  // Each tube runs one radius past its joints, so tubes overlap there like welded ones (and no two
  // share a vertex).
  for (const auto& e : ends) {
    const Vec3 d = (e[1] - e[0]).normalized();
    m.Append(MakeTube(e[0] - tube * d, e[1] + tube * d, tube, 20));
  }
  m.Append(MakeTube(Vec3(0.39, -0.26, 0.86), Vec3(0.39, 0.26, 0.86), 0.014, 20));  // handlebar
  m.Append(MakeBox(Vec3(0.26, 0.12, 0.05)), Placed(Vec3(-0.15, 0, 0.865)));          // saddle
  const Mat3 wheel_plane = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  for (const Vec3& hub : {rear, front}) {
    m.Append(MakeTorus(0.33, 0.022, 96, 16), Placed(hub, wheel_plane));  // tyre ring in the x-z plane
    m.Append(MakeTube(hub - Vec3(0, 0.05, 0), hub + Vec3(0, 0.05, 0), 0.025, 20));  // hub
  }
  m.source = "bicycle (bigrasp generator)";
  return m;
}

TriangleMesh LargeBox() {
  TriangleMesh m;
  m.Append(MakeBox(Vec3(0.60, 0.40, 0.30)), Placed(Vec3(0, 0, 0.15)));
  m.source = "large box (bigrasp generator)";
  return m;
}

// A bowl with two handles: thick-walled revolution (outer wall, rim, inner wall) plus two ring handles
// that sink into the wall.
TriangleMesh Bowl() {
  std::vector<Eigen::Vector2d> profile;
  const int n = 24;
  const double R = 0.16, H = 0.12, t = 0.012;
  for (int i = 0; i <= n; ++i) {  // outer wall, from the foot to the rim
    const double a = 0.5 * M_PI * i / n;
    profile.emplace_back(0.07 + (R - 0.07) * std::sin(a), H * (1 - std::cos(a)));
  }
  for (int i = n; i >= 0; --i) {  // inner wall, from the rim down to the bottom
    const double a = 0.5 * M_PI * i / n;
    profile.emplace_back(0.07 - t + (R - 0.07) * std::sin(a), t + (H - t) * (1 - std::cos(a)));
  }
  TriangleMesh m = MakeRevolution(profile, 72);
  const Mat3 upright = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  for (double side : {-1.0, 1.0}) {
    m.Append(MakeTorus(0.035, 0.010, 48, 16), Placed(Vec3(side * (R + 0.035), 0, 0.085), upright));
  }
  m.source = "bowl with two handles (bigrasp generator)";
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  try {
    WriteObj(Vase(), dir + "/vase.obj");
    WriteObj(Bicycle(), dir + "/bicycle.obj");
    WriteObj(LargeBox(), dir + "/box.obj");
    WriteObj(Bowl(), dir + "/bowl.obj");
  } catch (const Error& e) {
    std::fprintf(stderr, "bigrasp_make_objects: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
