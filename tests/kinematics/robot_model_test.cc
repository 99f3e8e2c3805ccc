#include "kinematics/robot_model.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <cstdlib>

#include "core/error.h"
#include "core/pose.h"
#include "kinematics/test_util.h"

namespace bigrasp {
namespace {

using testing::TempDir;
using testing::WriteText;

// Table values of armar3-kinematics.md are given to 4 decimals (positions) and 3 decimals (axes).
constexpr double kTablePositionTol = 6e-5;
constexpr double kTableAxisTol = 1.5e-3;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(RobotModelTest, ArmarZeroConfigurationMatchesPublishedFrames) {
  const RobotModel& model = testing::Armar3().model();
  const auto X_BK = model.ForwardKinematics(model.ZeroQ());
  auto p = [&](const char* link) { return X_BK[model.LinkIndex(link)].translation(); };
  EXPECT_LT((p("Center_of_Arms") - Vec3(0, 0.123, 1.375)).norm(), kTablePositionTol);
  EXPECT_LT((p("Elbow_L") - Vec3(-0.3122, 0.143, 1.0756)).norm(), kTablePositionTol);
  EXPECT_LT((p("Wrist_2_R") - Vec3(0.3195, 0.383, 1.0775)).norm(), kTablePositionTol);
  EXPECT_LT((p("GCP_L") - Vec3(-0.2898, 0.473, 1.111)).norm(), kTablePositionTol);
  EXPECT_LT((p("GCP_R") - Vec3(0.2898, 0.473, 1.111)).norm(), kTablePositionTol);
  EXPECT_LT((p("Thumb_R_J1") - Vec3(0.2964, 0.4482, 1.1636)).norm(), kTablePositionTol);
  // Frame orientations (columns = x, y, z axes in the base frame).
  Mat3 R_gcp_l;
  R_gcp_l.col(0) = Vec3(-0.183, 0.707, -0.683);
  R_gcp_l.col(1) = Vec3(-0.966, 0, 0.259);
  R_gcp_l.col(2) = Vec3(0.183, 0.707, 0.683);
  EXPECT_LT((X_BK[model.LinkIndex("GCP_L")].linear() - R_gcp_l).cwiseAbs().maxCoeff(), kTableAxisTol);
  Mat3 R_gcp_r;
  R_gcp_r.col(0) = Vec3(0.183, 0.707, -0.683);
  R_gcp_r.col(1) = Vec3(-0.966, 0, -0.259);
  R_gcp_r.col(2) = Vec3(-0.183, 0.707, 0.683);
  EXPECT_LT((X_BK[model.LinkIndex("GCP_R")].linear() - R_gcp_r).cwiseAbs().maxCoeff(), kTableAxisTol);
  Mat3 R_tcp_r;
  R_tcp_r.col(0) = Vec3(0.259, 0, -0.966);
  R_tcp_r.col(1) = Vec3(-0.966, 0, -0.259);
  R_tcp_r.col(2) = Vec3(0, 1, 0);
  EXPECT_LT((X_BK[model.LinkIndex("TCP_R")].linear() - R_tcp_r).cwiseAbs().maxCoeff(), kTableAxisTol);
  // Joint axes in the base frame at zero.
  const Joint& upperarm_l = model.joint(model.JointIndex("Upperarm_L"));
  EXPECT_LT((X_BK[upperarm_l.child_link].linear() * upperarm_l.axis_J - Vec3(0.259, 0, 0.966).normalized())
                .norm(),
            1e-9);
  EXPECT_EQ(model.num_q(), 4 + 2 * 7 + 2 * 10);
  EXPECT_EQ(model.link(model.root_link()).name, "Armar3_Base");
  // Limits converted from degrees.
  const int e = model.QIndex("Elbow_L");
  EXPECT_NEAR(model.q_lower()[e], -122.96 * M_PI / 180, 1e-12);
  EXPECT_NEAR(model.q_upper()[e], 55 * M_PI / 180, 1e-12);
}

TEST(RobotModelTest, Pr2ContinuousJointsAndMeshes) {
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotModel& model = testing::Pr2().model();
  const int i = model.QIndex("l_forearm_roll_joint");
  EXPECT_EQ(model.joint(model.JointIndex("l_forearm_roll_joint")).type, JointType::kContinuous);
  EXPECT_DOUBLE_EQ(model.q_lower()[i], -kContinuousLimit);
  EXPECT_DOUBLE_EQ(model.q_upper()[i], kContinuousLimit);
  const Link& base = model.link(model.LinkIndex("base_link"));
  ASSERT_FALSE(base.collision.empty());
  EXPECT_EQ(base.collision[0].type, Shape::Type::kMesh);
  EXPECT_EQ(base.collision[0].mesh_path,
            std::string(BIGRASP_SHARED_DATA) + "/robots/pr2/meshes/base_v0/base_L.stl");
  EXPECT_FALSE(base.visual.empty());
  // Mimic: value = multiplier * master + offset.
  const int master = model.QIndex("l_gripper_l_finger_joint");
  const int rpar = model.JointIndex("l_gripper_r_parallel_root_joint");
  EXPECT_TRUE(model.joint(rpar).is_mimic);
  EXPECT_EQ(model.joint(rpar).q_index, master);
  VecX q = model.ZeroQ();
  q[master] = 0.4;
  EXPECT_DOUBLE_EQ(model.JointValue(rpar, q), -0.4);
  EXPECT_THROW(model.QIndex("l_gripper_r_finger_joint"), Error);  // mimic, not actuated
}

constexpr const char* kMimicUrdf = R"(<?xml version="1.0"?>
<robot name="mimic_test">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <link name="d"><collision><origin xyz="0 0 0.1"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision></link>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jb" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="ja" multiplier="-2" offset="0.25"/></joint>
  <joint name="jc" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0 0.2 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="jb" multiplier="0.5" offset="0.1"/></joint>
  <joint name="jd" type="continuous"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/></joint>
</robot>
)";

TEST(RobotModelTest, MimicOfMimicResolvesToTheActuatedRoot) {
  const auto dir = TempDir("mimic");
  const RobotModel model = RobotModel::LoadUrdf(WriteText(dir / "mimic.urdf", kMimicUrdf));
  ASSERT_EQ(model.num_q(), 2);  // ja, jd
  EXPECT_EQ(model.q_names()[0], "ja");
  EXPECT_EQ(model.q_names()[1], "jd");
  VecX q(2);
  q << 0.3, 0.7;
  const double vb = -2 * 0.3 + 0.25;
  const double vc = 0.5 * vb + 0.1;
  EXPECT_DOUBLE_EQ(model.JointValue(model.JointIndex("jb"), q), vb);
  EXPECT_NEAR(model.JointValue(model.JointIndex("jc"), q), vc, 1e-15);
  // FK against a hand-written product.
  const auto X_BK = model.ForwardKinematics(q);
  Pose X = Pose::Identity();
  X = X * PoseFromXyzRpy(Vec3(0.1, 0, 0), Vec3::Zero()) * JointMotion(JointType::kRevolute, Vec3::UnitZ(), 0.3);
  X = X * PoseFromXyzRpy(Vec3(0.1, 0, 0), Vec3(0.3, 0, 0)) * JointMotion(JointType::kRevolute, Vec3::UnitY(), vb);
  X = X * PoseFromXyzRpy(Vec3(0, 0.2, 0), Vec3::Zero()) * JointMotion(JointType::kPrismatic, Vec3::UnitX(), vc);
  X = X * JointMotion(JointType::kContinuous, Vec3::UnitX(), 0.7);
  EXPECT_LT((X_BK[model.LinkIndex("d")].matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  // A chain through the mimics: one variable (ja) with the mimic columns folded in.
  const Chain chain = Chain::Between(model, "base", Pose::Identity(), "d", Pose::Identity());
  EXPECT_EQ(chain.dof(), 2);
  ChainWorkspace ws(chain);
  Mat6X J(6, 2);
  ChainJacobian(chain, q, ws, &J);
  const Mat6X J_fd = testing::FiniteDifferenceJacobian(chain, q, 1e-6, ws);
  EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-5);
  // Shapes.
  const Link& d = model.link(model.LinkIndex("d"));
  ASSERT_EQ(d.collision.size(), 1u);
  EXPECT_EQ(d.collision[0].type, Shape::Type::kBox);
  EXPECT_EQ(d.collision[0].box_size, Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(d.collision[0].X_KS.translation(), Vec3(0, 0, 0.1));
  EXPECT_TRUE(model.AreAdjacent(model.LinkIndex("c"), model.LinkIndex("d")));
  EXPECT_FALSE(model.AreAdjacent(model.LinkIndex("b"), model.LinkIndex("d")));
}

TEST(RobotModelTest, MissingUrdfFile) {
  const std::string msg = ErrorOf([] { RobotModel::LoadUrdf("/no/such/robot.urdf"); });
  EXPECT_EQ(msg, "load urdf '/no/such/robot.urdf': file not found");
}

TEST(RobotModelTest, MalformedUrdf) {
  const auto dir = TempDir("malformed");
  const std::string path = WriteText(dir / "bad.urdf", "<robot name='x'><link name='a'></robot>");
  const std::string msg = ErrorOf([&] { RobotModel::LoadUrdf(path); });
  EXPECT_NE(msg.find("load urdf '" + path + "': malformed URDF"), std::string::npos) << msg;
  // Well-formed XML but two root links.
  const std::string path2 =
      WriteText(dir / "two_roots.urdf", "<robot name='x'><link name='a'/><link name='b'/></robot>");
  const std::string msg2 = ErrorOf([&] { RobotModel::LoadUrdf(path2); });
  EXPECT_NE(msg2.find("malformed URDF"), std::string::npos) << msg2;
}

std::string MeshUrdf(const std::string& filename) {
  return "<robot name='m'><link name='a'><collision><geometry><mesh filename='" + filename +
         "' scale='2 2 2'/></geometry></collision></link></robot>";
}

TEST(RobotModelTest, MissingMesh) {
  const auto dir = TempDir("missing_mesh");
  const std::string path = WriteText(dir / "robot.urdf", MeshUrdf("meshes/nope.stl"));
  const std::string msg = ErrorOf([&] { RobotModel::LoadUrdf(path); });
  EXPECT_NE(msg.find("load urdf '" + path + "': link 'a': mesh 'meshes/nope.stl' not found"),
            std::string::npos)
      << msg;
}

TEST(RobotModelTest, RelativeAndPackageMeshPaths) {
  const auto dir = TempDir("mesh_paths");
  WriteText(dir / "meshes" / "part.stl", "solid x\nendsolid x\n");
  WriteText(dir / "pkgs" / "mypkg" / "m" / "part.stl", "solid x\nendsolid x\n");
  const RobotModel rel = RobotModel::LoadUrdf(WriteText(dir / "rel.urdf", MeshUrdf("meshes/part.stl")));
  EXPECT_EQ(rel.link(0).collision[0].mesh_path, (dir / "meshes" / "part.stl").string());
  EXPECT_EQ(rel.link(0).collision[0].mesh_scale, Vec3(2, 2, 2));
  const std::string pkg_urdf = WriteText(dir / "pkg.urdf", MeshUrdf("package://mypkg/m/part.stl"));
  const RobotModel pkg = RobotModel::LoadUrdf(pkg_urdf, {(dir / "pkgs").string()});
  EXPECT_EQ(pkg.link(0).collision[0].mesh_path, (dir / "pkgs" / "mypkg" / "m" / "part.stl").string());
  // Without a search path the package is not found ...
  const std::string msg = ErrorOf([&] { RobotModel::LoadUrdf(pkg_urdf); });
  EXPECT_NE(msg.find("mesh 'package://mypkg/m/part.stl' not found (package 'mypkg'"), std::string::npos)
      << msg;
  // ... but ROS_PACKAGE_PATH works too.
  setenv("ROS_PACKAGE_PATH", (dir / "pkgs").string().c_str(), 1);
  const RobotModel env = RobotModel::LoadUrdf(pkg_urdf);
  unsetenv("ROS_PACKAGE_PATH");
  EXPECT_EQ(env.link(0).collision[0].mesh_path, (dir / "pkgs" / "mypkg" / "m" / "part.stl").string());
}

TEST(RobotModelTest, UnsupportedJointTypeAndBadMimic) {
  const auto dir = TempDir("unsupported");
  const std::string floating = WriteText(
      dir / "floating.urdf",
      "<robot name='f'><link name='a'/><link name='b'/><joint name='j' type='floating'><parent "
      "link='a'/><child link='b'/></joint></robot>");
  EXPECT_NE(ErrorOf([&] { RobotModel::LoadUrdf(floating); }).find("joint 'j' has an unsupported type"),
            std::string::npos);
  const std::string mimic = WriteText(
      dir / "mimic.urdf",
      "<robot name='f'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent "
      "link='a'/><child link='b'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' "
      "velocity='1'/><mimic joint='ghost'/></joint></robot>");
  EXPECT_NE(ErrorOf([&] { RobotModel::LoadUrdf(mimic); })
                .find("mimic joint 'j' follows joint 'ghost' which does not exist"),
            std::string::npos);
}

TEST(RobotModelTest, NameLookupErrorsNameTheUrdf) {
  const RobotModel& model = testing::Armar3().model();
  const std::string msg = ErrorOf([&] { model.JointIndex("Elbow_X"); });
  EXPECT_NE(msg.find("armar3.urdf': no joint named 'Elbow_X'"), std::string::npos) << msg;
  EXPECT_EQ(model.FindLink("nope"), -1);
  EXPECT_GE(model.FindLink("GCP_L"), 0);
}

// Fuzzer finding (tests/fuzz/fuzz_robot.cc, minimised in tests/data/fuzz_regressions/robot/): links
// of a joint loop that misses the root were dropped silently (and urdfdom's model leaked: under
// ASan/LSan this test also checks that the parsed model is freed).
TEST(RobotModelTest, FuzzJointLoopOutsideTheTreeIsRefused) {
  const std::string self_loop =
      std::string(BIGRASP_SOURCE_DIR) + "/tests/data/fuzz_regressions/robot/self_loop_joint/robot.urdf";
  EXPECT_EQ(ErrorOf([&] { RobotModel::LoadUrdf(self_loop); }),
            "load urdf '" + self_loop +
                "': link 'finger' is not connected to the root link 'base' (its joints form a loop, e.g. a joint "
                "whose parent is its own child); a URDF must be a tree");
  // Two links, each the other's parent, beside the root.
  const auto dir = TempDir("joint_loop");
  const std::string two = WriteText(
      dir / "two_link_loop.urdf",
      "<robot name='x'><link name='base'/><link name='a'/><link name='b'/>"
      "<joint name='ja' type='fixed'><parent link='a'/><child link='b'/></joint>"
      "<joint name='jb' type='fixed'><parent link='b'/><child link='a'/></joint></robot>");
  EXPECT_NE(ErrorOf([&] { RobotModel::LoadUrdf(two); }).find("link 'a' is not connected to the root link 'base'"),
            std::string::npos);
}

// Fuzzer finding: a joint whose parent is its own child, on a link that already has a parent, left
// two root links; urdfdom failed on them after building a reference cycle and leaked its model
// before bigrasp could cut it. The joint graph is now checked on the XML, before urdfdom (under
// ASan/LSan this test also checks that nothing leaks).
TEST(RobotModelTest, FuzzSelfJointOnALinkWithAParentIsRefusedBeforeUrdfdom) {
  const std::string urdf = std::string(BIGRASP_SOURCE_DIR) +
                           "/tests/data/fuzz_regressions/robot/self_joint_leaves_two_roots/robot.urdf";
  EXPECT_EQ(ErrorOf([&] { RobotModel::LoadUrdf(urdf); }),
            "load urdf '" + urdf +
                "': link 'right_fa_1' is the child of two joints, 'right_fa_j1' and 'right_fa_j2' (a kinematic loop "
                "or a link with two parents); a URDF must be a tree: every link but the root has one parent joint");
  // A forest without loops is left to urdfdom, whose message names both roots.
  const auto dir = TempDir("two_roots");
  const std::string two_roots = WriteText(
      dir / "two_roots.urdf",
      "<robot name='x'><link name='base'/><link name='a'/><link name='b'/>"
      "<joint name='ja' type='fixed'><parent link='base'/><child link='a'/></joint></robot>");
  EXPECT_NE(ErrorOf([&] { RobotModel::LoadUrdf(two_roots); }).find("Two root links found"), std::string::npos);
}

}  // namespace
}  // namespace bigrasp
