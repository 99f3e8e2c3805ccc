#include "geometry/stable_poses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee 1983).
double TriangleSolidAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return std::abs(2.0 * std::atan2(num, den));
}

// Solid angle of a centred a x b rectangle (full side lengths) at distance d.
double RectangleSolidAngle(double a, double b, double d) {
  const double ha = a / 2, hb = b / 2;
  return 4.0 * std::atan(ha * hb / (d * std::sqrt(ha * ha + hb * hb + d * d)));
}

// The pose checks every result must pass: the plane is z = 0 of S, nothing below it, the support
// polygon on it, the COM straight above the origin at the stated height, S's x the object's x
// projected.
void ExpectRestsOnPlane(const TriangleMesh& mesh, const Vec3& com, const std::vector<StablePose>& poses) {
  double sum = 0.0;
  for (size_t k = 0; k < poses.size(); ++k) {
    const StablePose& p = poses[k];
    sum += p.probability;
    SCOPED_TRACE(mesh.source + " pose " + std::to_string(k));
    EXPECT_NEAR(p.n_O.norm(), 1.0, 1e-12);
    for (const Vec3& v : mesh.vertices) EXPECT_GE((p.X_SO * v).z(), -1e-9);
    for (const Vec3& v : p.polygon_O) EXPECT_NEAR((p.X_SO * v).z(), 0.0, 1e-9);
    const Vec3 com_S = p.X_SO * com;
    EXPECT_NEAR(com_S.x(), 0.0, 1e-9);
    EXPECT_NEAR(com_S.y(), 0.0, 1e-9);
    EXPECT_NEAR(com_S.z(), p.com_height, 1e-9);
    EXPECT_GT(p.com_height, 0.0);
    EXPECT_NEAR((p.X_SO * p.p_OP_O).norm(), 0.0, 1e-9);
    // The face normal points down in S.
    EXPECT_NEAR((p.X_SO.linear() * p.n_O - Vec3(0, 0, -1)).norm(), 0.0, 1e-12);
    const Vec3 x_O = p.X_SO.linear().transpose() * Vec3::UnitX();
    const Vec3 proj = Vec3::UnitX() - Vec3::UnitX().dot(p.n_O) * p.n_O;
    if (proj.norm() > 1e-3) {
      EXPECT_NEAR((x_O - proj.normalized()).norm(), 0.0, 1e-12);
    }
    EXPECT_GT(p.area, 0.0);
    if (k > 0) {
      EXPECT_GE(poses[k - 1].probability, p.probability);
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

// Index of the pose whose normal is n (within 1e-9), or -1.
int FindPose(const std::vector<StablePose>& poses, const Vec3& n) {
  for (size_t k = 0; k < poses.size(); ++k)
    if ((poses[k].n_O - n).norm() < 1e-9) return static_cast<int>(k);
  return -1;
}

TEST(StablePoses, FibonacciSphereIsUnitAndBalanced) {
  const std::vector<Vec3> d = FibonacciSphere(20000);
  ASSERT_EQ(d.size(), 20000u);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : d) {
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    mean += v;
  }
  EXPECT_LT((mean / 20000.0).norm(), 1e-3);
  EXPECT_THROW(FibonacciSphere(0), Error);
}

TEST(StablePoses, CubeHasSixEqualPoses) {
  const TriangleMesh cube = MakeBox(Vec3(0.1, 0.1, 0.1));
  const std::vector<StablePose> poses = ComputeStablePoses(cube, Vec3::Zero());
  ASSERT_EQ(poses.size(), 6u);
  for (const StablePose& p : poses) {
    EXPECT_NEAR(p.probability, 1.0 / 6.0, 0.01);
    EXPECT_NEAR(p.com_height, 0.05, 1e-12);
    EXPECT_NEAR(p.area, 0.01, 1e-12);
    EXPECT_EQ(p.polygon_O.size(), 4u);  // the two triangles of a side merged into one square
    EXPECT_EQ(p.basin_faces, 1);
    EXPECT_NEAR(p.edge_clearance, 0.05, 1e-12);
  }
  ExpectRestsOnPlane(cube, Vec3::Zero(), poses);
  std::printf("cube probabilities:");
  for (const StablePose& p : poses) std::printf(" %.5f", p.probability);
  std::printf("\n");
}

// 0.4 x 0.2 x 0.1 box: every face is stable (no rolling), so each probability is the face's solid
// angle from the centre over 4 pi.
TEST(StablePoses, BoxMatchesRectangleSolidAnglesAndRandomDrops) {
  const Vec3 size(0.4, 0.2, 0.1);
  const TriangleMesh box = MakeBox(size);
  const std::vector<StablePose> poses = ComputeStablePoses(box, Vec3::Zero());
  ASSERT_EQ(poses.size(), 6u);
  ExpectRestsOnPlane(box, Vec3::Zero(), poses);
  // Order: the largest pair (normal +-z), the middle pair (+-y), the smallest (+-x).
  for (int k = 0; k < 6; ++k) {
    const int axis = 2 - k / 2;
    EXPECT_NEAR(std::abs(poses[static_cast<size_t>(k)].n_O[axis]), 1.0, 1e-12) << "pose " << k;
  }
  for (int pair = 0; pair < 3; ++pair)
    EXPECT_NEAR(poses[2 * pair].probability, poses[2 * pair + 1].probability, 0.005) << "pair " << pair;
  EXPECT_GT(poses[1].probability, poses[2].probability + 0.1);
  EXPECT_GT(poses[3].probability, poses[4].probability + 0.05);

  // Analytic: the rectangle face of the box seen from its centre.
  const double omega_z = RectangleSolidAngle(size.x(), size.y(), size.z() / 2) / (4 * M_PI);
  const double omega_y = RectangleSolidAngle(size.x(), size.z(), size.y() / 2) / (4 * M_PI);
  const double omega_x = RectangleSolidAngle(size.y(), size.z(), size.x() / 2) / (4 * M_PI);
  EXPECT_NEAR(2 * (omega_x + omega_y + omega_z), 1.0, 1e-9);
  const double expected[3] = {omega_z, omega_y, omega_x};
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(poses[static_cast<size_t>(k)].probability, expected[k / 2], 0.003) << "pose " << k;

  // Independent estimate: uniformly random orientations (Shoemake quaternions from a seeded Rng),
  // "down" = -z of the world seen in O, the face the ray from the centre exits through found from
  // the box's half sizes (the largest |g_i| / half_i).
  Rng rng(7);
  const int drops = 40000;
  std::vector<int> hits(6, 0);  // +x -x +y -y +z -z
  for (int i = 0; i < drops; ++i) {
    const double u1 = rng.Uniform(), u2 = rng.Uniform(), u3 = rng.Uniform();
    const Quat q(std::sqrt(u1) * std::cos(2 * M_PI * u3), std::sqrt(1 - u1) * std::sin(2 * M_PI * u2),
                 std::sqrt(1 - u1) * std::cos(2 * M_PI * u2), std::sqrt(u1) * std::sin(2 * M_PI * u3));
    const Vec3 g_O = q.toRotationMatrix().transpose() * Vec3(0, 0, -1);
    int best = 0;
    double best_v = -1;
    for (int a = 0; a < 3; ++a) {
      const double v = std::abs(g_O[a]) / (size[a] / 2);
      if (v > best_v) best_v = v, best = 2 * a + (g_O[a] < 0 ? 1 : 0);
    }
    ++hits[static_cast<size_t>(best)];
  }
  for (int f = 0; f < 6; ++f) {
    Vec3 n = Vec3::Zero();
    n[f / 2] = f % 2 == 0 ? 1.0 : -1.0;
    const int k = FindPose(poses, n);
    ASSERT_GE(k, 0) << "face " << f;
    EXPECT_NEAR(poses[static_cast<size_t>(k)].probability, static_cast<double>(hits[static_cast<size_t>(f)]) / drops,
                0.02)
        << "face " << f;
  }
  std::printf("box probabilities (analytic %.5f %.5f %.5f):", omega_z, omega_y, omega_x);
  for (const StablePose& p : poses) std::printf(" %.5f", p.probability);
  std::printf("\n");
}

// A prism over an obtuse triangle A B C (x-z plane, extruded along y): M's projection onto the side
// AB falls beyond B, so the object tips over B's edge onto BC; AB's basin adds to BC's.
TEST(StablePoses, WedgeUnstableFaceRollsToItsNeighbour) {
  const double w = 0.1;
  const Eigen::Vector2d A(0, 0), B(0.1, 0), C(0.25, 0.03);
  TriangleMesh m;
  m.source = "wedge";
  for (const Eigen::Vector2d& p : {A, B, C}) m.vertices.emplace_back(p.x(), -w / 2, p.y());
  for (const Eigen::Vector2d& p : {A, B, C}) m.vertices.emplace_back(p.x(), w / 2, p.y());
  // A=0 B=1 C=2 at y=-w/2, A'=3 B'=4 C'=5 at y=+w/2; outward orientation.
  m.triangles = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  const Eigen::Vector2d G = (A + B + C) / 3;
  const Vec3 com(G.x(), 0, G.y());
  const std::vector<StablePose> poses = ComputeStablePoses(m, com);
  ExpectRestsOnPlane(m, com, poses);
  ASSERT_EQ(poses.size(), 4u);  // BC, CA and the two triangular ends; AB is unstable
  EXPECT_LT(FindPose(poses, Vec3(0, 0, -1)), 0) << "the side AB must not be a pose";

  // Solid angles from M of each side (rectangles as two triangles), analytic.
  auto side = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    const Vec3 p0(p.x(), -w / 2, p.y()), p1(p.x(), w / 2, p.y()), q0(q.x(), -w / 2, q.y()), q1(q.x(), w / 2, q.y());
    return (TriangleSolidAngle(p0 - com, q0 - com, q1 - com) + TriangleSolidAngle(p0 - com, q1 - com, p1 - com)) /
           (4 * M_PI);
  };
  const double ab = side(A, B), bc = side(B, C), ca = side(C, A);
  const double end = TriangleSolidAngle(Vec3(A.x(), w / 2, A.y()) - com, Vec3(B.x(), w / 2, B.y()) - com,
                                        Vec3(C.x(), w / 2, C.y()) - com) /
                     (4 * M_PI);
  EXPECT_NEAR(ab + bc + ca + 2 * end, 1.0, 1e-9);
  const Vec3 n_bc = Vec3(-(C - B).y(), 0, (C - B).x()).normalized();
  const Vec3 n_ca = Vec3(-(A - C).y(), 0, (A - C).x()).normalized();
  const int k_bc = FindPose(poses, -n_bc.dot(com - Vec3(B.x(), 0, B.y())) > 0 ? n_bc : -n_bc);
  const int k_ca = FindPose(poses, -n_ca.dot(com - Vec3(C.x(), 0, C.y())) > 0 ? n_ca : -n_ca);
  ASSERT_GE(k_bc, 0);
  ASSERT_GE(k_ca, 0);
  EXPECT_NEAR(poses[static_cast<size_t>(k_bc)].probability, ab + bc, 0.005);
  EXPECT_EQ(poses[static_cast<size_t>(k_bc)].basin_faces, 2);
  EXPECT_NEAR(poses[static_cast<size_t>(k_ca)].probability, ca, 0.005);
  for (double y : {1.0, -1.0}) {
    const int k = FindPose(poses, Vec3(0, y, 0));
    ASSERT_GE(k, 0);
    EXPECT_NEAR(poses[static_cast<size_t>(k)].probability, end, 0.005);
  }
  std::printf("wedge: AB %.4f + BC %.4f -> BC pose %.4f; CA %.4f -> %.4f\n", ab, bc,
              poses[static_cast<size_t>(k_bc)].probability, ca, poses[static_cast<size_t>(k_ca)].probability);
}

// A tall cone (r 5 cm, h 30 cm): M sits a quarter of the height above the base, so it rests on the base
// and on each of its 32 side facets (M's foot on a side facet lies beyond the base rim's edge, inside);
// the base's probability is the base polygon's solid angle from M, and most drops end on a side.
TEST(StablePoses, TallConeRestsOnBaseAndSides) {
  const double r = 0.05, h = 0.3;
  const int segments = 32;
  const TriangleMesh cone = MakeRevolution({{r, 0.0}, {0.0, h}}, segments);
  const Vec3 com(0, 0, h / 4);  // solid cone
  const std::vector<StablePose> poses = ComputeStablePoses(cone, com);
  ExpectRestsOnPlane(cone, com, poses);
  ASSERT_EQ(poses.size(), static_cast<size_t>(segments + 1));
  const int k_base = FindPose(poses, Vec3(0, 0, -1));
  ASSERT_GE(k_base, 0);
  const StablePose& base = poses[static_cast<size_t>(k_base)];
  ASSERT_EQ(base.polygon_O.size(), static_cast<size_t>(segments));
  double omega = 0.0;
  for (size_t i = 0; i < base.polygon_O.size(); ++i)
    omega += TriangleSolidAngle(base.p_OP_O - com, base.polygon_O[i] - com,
                                base.polygon_O[(i + 1) % base.polygon_O.size()] - com);
  EXPECT_NEAR(base.probability, omega / (4 * M_PI), 0.003);
  EXPECT_NEAR(base.com_height, h / 4, 1e-12);
  EXPECT_LT(base.probability, 0.5);
  std::printf("cone: base %.4f (solid angle %.4f), each side ~%.4f\n", base.probability, omega / (4 * M_PI),
              poses[k_base == 0 ? 1 : 0].probability);
}

// A tessellated cylinder: the caps' triangles merge into 32-gons; the sides are 32 stable faces.
TEST(StablePoses, CylinderCapsAreMergedPolygons) {
  const TriangleMesh cyl = MakeCylinder(0.05, 0.3, 32);
  const std::vector<StablePose> poses = ComputeStablePoses(cyl, Vec3::Zero());
  ASSERT_EQ(poses.size(), 34u);
  ExpectRestsOnPlane(cyl, Vec3::Zero(), poses);
  int caps = 0;
  for (const StablePose& p : poses) {
    if (std::abs(p.n_O.z()) < 1 - 1e-9) continue;
    ++caps;
    EXPECT_EQ(p.polygon_O.size(), 32u);
    EXPECT_NEAR(p.area, 0.5 * 32 * 0.05 * 0.05 * std::sin(2 * M_PI / 32), 1e-9);
  }
  EXPECT_EQ(caps, 2);
  // A long cylinder mostly lies on its side.
  EXPECT_LT(std::abs(poses[0].n_O.z()), 1e-9);
}

TEST(StablePoses, Deterministic) {
  const TriangleMesh m = MakeTorus(0.1, 0.03, 24, 12);
  const Vec3 com(0.001, -0.002, 0.0005);
  StablePoseOptions o;
  o.num_directions = 5000;
  const std::vector<StablePose> a = ComputeStablePoses(m, com, o), b = ComputeStablePoses(m, com, o);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].probability, b[k].probability);
    EXPECT_EQ(a[k].n_O, b[k].n_O);
    EXPECT_TRUE(a[k].X_SO.matrix() == b[k].X_SO.matrix());
    EXPECT_EQ(a[k].polygon_O, b[k].polygon_O);
  }
  ExpectRestsOnPlane(m, com, a);
}

TEST(StablePoses, BadInputIsAnError) {
  TriangleMesh flat;
  flat.source = "flat.obj";
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  flat.triangles = {{0, 1, 2}, {0, 2, 3}};
  try {
    ComputeStablePoses(flat, Vec3(0.5, 0.5, 0));
    ADD_FAILURE() << "flat mesh accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("flat.obj"), std::string::npos) << e.what();
  }
  TriangleMesh cube = MakeBox(Vec3(0.1, 0.1, 0.1));
  cube.source = "cube";
  EXPECT_THROW(ComputeStablePoses(cube, Vec3(0.2, 0, 0)), Error);   // COM outside
  EXPECT_THROW(ComputeStablePoses(cube, Vec3(0.05, 0, 0)), Error);  // COM on a face
  StablePoseOptions o;
  o.num_directions = 0;
  EXPECT_THROW(ComputeStablePoses(cube, Vec3::Zero(), o), Error);
}

TEST(StablePoses, RestingObjectPosesOnATable) {
  const TriangleMesh box = MakeBox(Vec3(0.4, 0.2, 0.1));
  const std::vector<StablePose> poses = ComputeStablePoses(box, Vec3::Zero());
  RestingPlacement table;
  table.X_BT = Pose::Identity();
  table.X_BT.translation() = Vec3(0.6, -0.1, 0.0);
  table.X_BT.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix();
  table.h_min = 0.7;
  table.h_max = 0.9;
  table.height_steps = 3;
  table.yaw_steps = 4;
  const std::vector<Pose> X_BO = RestingObjectPoses(poses[2], table);
  ASSERT_EQ(X_BO.size(), 12u);
  for (size_t i = 0; i < X_BO.size(); ++i) {
    const double h = 0.7 + 0.1 * static_cast<double>(i / 4);
    const Pose X_TO = table.X_BT.inverse() * X_BO[i];
    double z_min = 1e9;
    for (const Vec3& v : box.vertices) z_min = std::min(z_min, (X_TO * v).z());
    EXPECT_NEAR(z_min, h, 1e-9) << i;
    const Vec3 com_T = X_TO * Vec3::Zero();
    EXPECT_NEAR((com_T - Vec3(0, 0, h + poses[2].com_height)).norm(), 0.0, 1e-9) << i;
    // Yaw k * 90 deg about T's z relative to the yaw-0 pose of the same height.
    const Pose X_TO0 = table.X_BT.inverse() * X_BO[i - i % 4];
    const Mat3 R = X_TO.linear() * X_TO0.linear().transpose();
    EXPECT_NEAR((R - Eigen::AngleAxisd(M_PI / 2 * static_cast<double>(i % 4), Vec3::UnitZ()).toRotationMatrix()).norm(),
                0.0, 1e-12)
        << i;
  }
  table.height_steps = 1;
  table.yaw_steps = 1;
  const std::vector<Pose> one = RestingObjectPoses(poses[0], table);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR((table.X_BT.inverse() * one[0] * Vec3::Zero()).z(), 0.8 + poses[0].com_height, 1e-12);
  table.h_min = 1.0;
  EXPECT_THROW(RestingObjectPoses(poses[0], table), Error);
  table.h_min = 0.7;
  table.yaw_steps = 0;
  EXPECT_THROW(RestingObjectPoses(poses[0], table), Error);
}

}  // namespace
}  // namespace bigrasp
