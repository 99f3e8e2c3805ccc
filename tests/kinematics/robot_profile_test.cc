#include "kinematics/robot_profile.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/hash.h"
#include "core/rng.h"
#include "kinematics/test_util.h"

namespace bigrasp {
namespace {

using testing::TempDir;
using testing::WriteText;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(RobotProfileTest, Armar3LoadsAndPassesChecks) {
  const RobotProfile& p = testing::Armar3();
  EXPECT_EQ(p.name(), "armar3");
  EXPECT_TRUE(p.Check().empty());
  EXPECT_EQ(p.ArmsChain().dof(), 14);
  EXPECT_EQ(p.BaseChain().dof(), 4);
  EXPECT_EQ(p.ArmChain(Side::kLeft).dof(), 7);
  EXPECT_EQ(p.ArmChain(Side::kRight).dof(), 7);
  EXPECT_EQ(p.hand(Side::kLeft).fingers.size(), 5u);
  EXPECT_EQ(p.urdf_sha256(), Sha256File(p.urdf_path()));
  EXPECT_EQ(p.profile_sha256(), Sha256File(p.profile_path()));
  EXPECT_EQ(p.profile_sha256().size(), 64u);
  // Adjacent and SRDF pairs are ignored; two fingers of one hand are not.
  const RobotModel& m = p.model();
  EXPECT_TRUE(p.IsIgnoredPair(m.LinkIndex("Elbow_L"), m.LinkIndex("Upperarm_L")));
  EXPECT_TRUE(p.IsIgnoredPair(m.LinkIndex("Index_L_J0"), m.LinkIndex("Hand_Palm_1_L")));
  EXPECT_TRUE(p.IsIgnoredPair(m.LinkIndex("Underarm_R"), m.LinkIndex("Upperarm_R")));
  EXPECT_FALSE(p.IsIgnoredPair(m.LinkIndex("Index_L_J1"), m.LinkIndex("Middle_L_J1")));
  EXPECT_FALSE(p.IsIgnoredPair(m.LinkIndex("Upperarm_L"), m.LinkIndex("Hip_Yaw")));
  // Hand closure.
  VecX q = p.OpenHandsQ();
  p.SetHandClosure(Side::kRight, 1.0, &q);
  EXPECT_DOUBLE_EQ(q[m.QIndex("Thumb_R_J1")], p.hand(Side::kRight).fingers[0].closed[1]);
  EXPECT_DOUBLE_EQ(q[m.QIndex("Thumb_L_J1")], 0.0);
}

TEST(RobotProfileTest, GraspFramesFromTreeForwardKinematics) {
  const RobotProfile& p = testing::Armar3();
  const auto X_BK = p.model().ForwardKinematics(p.OpenHandsQ());
  const Pose X_BL = p.X_BG(Side::kLeft, X_BK);
  EXPECT_LT((X_BL.translation() - Vec3(-0.2898, 0.473, 1.111)).norm(), 1e-4);
  EXPECT_TRUE(X_BL.isApprox(p.X_BG(Side::kLeft, p.OpenHandsQ())));
}

TEST(RobotProfileTest, Pr2AndYumiProfiles) {
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&testing::Pr2(), &testing::Yumi()}) {
    SCOPED_TRACE(p->name());
    EXPECT_TRUE(p->Check().empty());
    EXPECT_EQ(p->ArmsChain().dof(), 14);
    EXPECT_EQ(p->ArmChain(Side::kLeft).dof(), 7);
    ASSERT_EQ(p->hand(Side::kLeft).fingers.size(), 1u);
  }
  EXPECT_EQ(testing::Pr2().BaseChain().dof(), 1);  // torso lift
  EXPECT_EQ(testing::Yumi().BaseChain().dof(), 0);
}

// ---- bad profiles ----------------------------------------------------------------------------
nlohmann::json Armar3Json() {
  std::ifstream in(testing::Armar3Profile());
  return nlohmann::json::parse(in);
}

// Writes a modified ARMAR-III profile into dir (URDF referenced by absolute path).
std::string WriteProfile(const std::filesystem::path& dir, nlohmann::json j) {
  const std::string src = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/";
  j["urdf"] = src + "armar3.urdf";
  if (j.contains("srdf")) j["srdf"] = src + "armar3.srdf";
  return WriteText(dir / "robot.json", j.dump(2));
}

TEST(RobotProfileTest, MissingLinkIsNamed) {
  const auto dir = TempDir("profile_missing_link");
  auto j = Armar3Json();
  j["hands"]["left"]["links"].push_back("foo");
  const std::string path = WriteProfile(dir, j);
  EXPECT_EQ(ErrorOf([&] { RobotProfile::Load(path); }),
            "load profile '" + path + "': hand 'left' names link 'foo' which is not in 'armar3.urdf'");
}

TEST(RobotProfileTest, MissingJointIsNamed) {
  const auto dir = TempDir("profile_missing_joint");
  auto j = Armar3Json();
  j["hands"]["right"]["fingers"][1]["joints"][0] = "Index_R_J9";
  const std::string path = WriteProfile(dir, j);
  EXPECT_EQ(ErrorOf([&] { RobotProfile::Load(path); }),
            "load profile '" + path +
                "': hand 'right' finger 'index' names joint 'Index_R_J9' which is not in 'armar3.urdf'");
}

TEST(RobotProfileTest, OtherBadFields) {
  const auto dir = TempDir("profile_bad_fields");
  {
    auto j = Armar3Json();
    j["center_of_arms_link"] = "Chest";
    const std::string path = WriteProfile(dir, j);
    EXPECT_NE(ErrorOf([&] { RobotProfile::Load(path); })
                  .find("center_of_arms_link names link 'Chest' which is not in 'armar3.urdf'"),
              std::string::npos);
  }
  {
    auto j = Armar3Json();
    j.erase("base_link");
    const std::string path = WriteProfile(dir, j);
    EXPECT_EQ(ErrorOf([&] { RobotProfile::Load(path); }),
              "load profile '" + path + "': missing field 'base_link'");
  }
  {
    auto j = Armar3Json();
    j["base_link"] = "Platform";
    const std::string path = WriteProfile(dir, j);
    EXPECT_NE(ErrorOf([&] { RobotProfile::Load(path); }).find("must be the URDF's root link 'Armar3_Base'"),
              std::string::npos);
  }
  {
    auto j = Armar3Json();
    j["collision"]["ignore_pairs"].push_back({"Upperarm_L", "Hippo"});
    const std::string path = WriteProfile(dir, j);
    EXPECT_NE(ErrorOf([&] { RobotProfile::Load(path); })
                  .find("collision ignore pair names link 'Hippo' which is not in 'armar3.urdf'"),
              std::string::npos);
  }
  {
    auto j = Armar3Json();
    j["hands"]["left"]["fingers"][0]["open"] = {0.0};
    const std::string path = WriteProfile(dir, j);
    EXPECT_NE(ErrorOf([&] { RobotProfile::Load(path); }).find("need one value per joint"), std::string::npos);
  }
  {
    auto j = Armar3Json();
    j["hands"]["left"]["max_grasp_raduis"] = 0.05;
    const std::string path = WriteProfile(dir, j);
    EXPECT_EQ(ErrorOf([&] { RobotProfile::Load(path); }),
              "load profile '" + path + "': unknown field 'hands.left.max_grasp_raduis'");
  }
  {
    const std::string path = WriteText(dir / "broken.json", "{ \"name\": ");
    EXPECT_NE(ErrorOf([&] { RobotProfile::Load(path); }).find("load profile '" + path + "': malformed JSON"),
              std::string::npos);
  }
}

TEST(RobotProfileTest, SrdfPairsInAnyAttributeOrder) {
  const auto dir = TempDir("profile_srdf");
  auto j = Armar3Json();
  const std::string src = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/";
  j["urdf"] = src + "armar3.urdf";
  j["srdf"] = "my.srdf";
  WriteText(dir / "my.srdf",
            "<robot name='armar3'>\n  <disable_collisions reason=\"x\" link2='Upperarm_L'\n"
            "    link1 = \"Hip_Yaw\"/>\n</robot>\n");
  const std::string path = WriteText(dir / "robot.json", j.dump());
  const RobotProfile p = RobotProfile::Load(path);
  const RobotModel& m = p.model();
  EXPECT_TRUE(p.IsIgnoredPair(m.LinkIndex("Upperarm_L"), m.LinkIndex("Hip_Yaw")));
  EXPECT_FALSE(p.IsIgnoredPair(m.LinkIndex("Index_L_J0"), m.LinkIndex("Hand_Palm_1_L")));  // not in my.srdf
  WriteText(dir / "my.srdf", "<robot><disable_collisions link1='Hip_Yaw' link2='Nose'/></robot>");
  EXPECT_NE(ErrorOf([&] { RobotProfile::Load(path); })
                .find("collision ignore pair names link 'Nose' which is not in 'armar3.urdf'"),
            std::string::npos);
}

TEST(RobotProfileTest, MissingUrdfFile) {
  const auto dir = TempDir("profile_missing_urdf");
  auto j = Armar3Json();
  const std::string path = WriteText(dir / "robot.json", j.dump());  // urdf relative: not there
  EXPECT_EQ(ErrorOf([&] { RobotProfile::Load(path); }),
            "load profile '" + path + "': urdf 'armar3.urdf' not found (looked for '" +
                (dir / "armar3.urdf").string() + "')");
  EXPECT_EQ(ErrorOf([] { RobotProfile::Load("/no/profile.json"); }),
            "load profile '/no/profile.json': file not found");
}

// ---- zero configuration free of self-collision (for the pairs that are not ignored) ----------
// A sampling check: points on the surface of each shape must not lie inside a shape of another
// link (exact inside tests for box / cylinder / sphere). Catches overlaps deeper than ~2 mm.
struct WorldShape {
  int link;
  Shape shape;
  Pose X_BS;
};

bool Inside(const WorldShape& s, const Vec3& p_B, double margin) {
  const Vec3 p = s.X_BS.inverse() * p_B;
  switch (s.shape.type) {
    case Shape::Type::kSphere:
      return p.norm() < s.shape.radius - margin;
    case Shape::Type::kBox:
      return (p.cwiseAbs() - (0.5 * s.shape.box_size - Vec3::Constant(margin))).maxCoeff() < 0;
    case Shape::Type::kCylinder:
      return std::abs(p.z()) < 0.5 * s.shape.length - margin && p.head<2>().norm() < s.shape.radius - margin;
    case Shape::Type::kMesh:
      return false;
  }
  return false;
}

std::vector<Vec3> SurfaceSamples(const WorldShape& s, Rng& rng, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    Vec3 p = Vec3::Zero();
    switch (s.shape.type) {
      case Shape::Type::kSphere:
        p = s.shape.radius * rng.UnitVector();
        break;
      case Shape::Type::kBox: {
        const Vec3 h = 0.5 * s.shape.box_size;
        p = Vec3(rng.Uniform(-h.x(), h.x()), rng.Uniform(-h.y(), h.y()), rng.Uniform(-h.z(), h.z()));
        const int axis = static_cast<int>(rng.UniformInt(3));
        p[axis] = rng.Uniform() < 0.5 ? -h[axis] : h[axis];
        break;
      }
      case Shape::Type::kCylinder: {
        const double a = rng.Uniform(0, 2 * M_PI);
        const double z = rng.Uniform(-0.5, 0.5) * s.shape.length;
        if (i % 4 == 0) {  // caps
          const double r = s.shape.radius * std::sqrt(rng.Uniform());
          p = Vec3(r * std::cos(a), r * std::sin(a), (i % 8 == 0 ? 0.5 : -0.5) * s.shape.length);
        } else {
          p = Vec3(s.shape.radius * std::cos(a), s.shape.radius * std::sin(a), z);
        }
        break;
      }
      case Shape::Type::kMesh:
        continue;
    }
    out.push_back(s.X_BS * p);
  }
  return out;
}

TEST(RobotProfileTest, Armar3ZeroConfigurationHasNoSelfCollision) {
  const RobotProfile& p = testing::Armar3();
  const RobotModel& m = p.model();
  for (double closure : {0.0}) {
    VecX q = p.OpenHandsQ();
    p.SetHandClosure(Side::kLeft, closure, &q);
    p.SetHandClosure(Side::kRight, closure, &q);
    const auto X_BK = m.ForwardKinematics(q);
    std::vector<WorldShape> shapes;
    for (int k = 0; k < m.num_links(); ++k) {
      for (const Shape& s : m.link(k).collision) shapes.push_back({k, s, X_BK[k] * s.X_KS});
    }
    ASSERT_GT(shapes.size(), 30u);
    Rng rng(99);
    constexpr double kMargin = 0.002;  // m: touching within 2 mm is not reported
    for (const auto& a : shapes) {
      const auto samples = SurfaceSamples(a, rng, 3000);
      for (const auto& b : shapes) {
        if (a.link == b.link || p.IsIgnoredPair(a.link, b.link)) continue;
        int inside = 0;
        for (const Vec3& s : samples) inside += Inside(b, s, kMargin);
        EXPECT_EQ(inside, 0) << m.link(a.link).name << " overlaps " << m.link(b.link).name;
      }
    }
  }
}

// ---- stored joint maps (RobotProfile::ConfigurationFromJoints: query, solve and render) ----------

TEST(RobotProfileTest, JointMapStartsFromOpenHandsAndSetsTheNamedJoints) {
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotProfile& p = testing::Pr2();  // open grippers at 0.548 rad, mimic finger joints
  const RobotModel& m = p.model();
  JointOverrides ov{{0, 1.0}};  // cleared by the call
  // An empty map: the reference configuration with both hands open (not ZeroQ's fingers).
  const VecX q0 = p.ConfigurationFromJoints({}, "test", &ov);
  EXPECT_TRUE(ov.empty());
  ASSERT_EQ(q0.size(), m.num_q());
  EXPECT_EQ(q0, p.OpenHandsQ());
  int open_nonzero = 0;
  for (Side side : {Side::kLeft, Side::kRight})
    for (const FingerSpec& f : p.hand(side).fingers)
      for (size_t i = 0; i < f.joints.size(); ++i) {
        EXPECT_EQ(q0[f.q_indices[i]], f.open[i]) << f.joints[i];
        open_nonzero += f.open[i] != 0.0;
      }
  EXPECT_GT(open_nonzero, 0) << "every open value is 0: open hands and ZeroQ cannot be told apart";
  for (int i = 0; i < m.num_q(); ++i) {
    bool finger = false;
    for (Side side : {Side::kLeft, Side::kRight})
      for (const FingerSpec& f : p.hand(side).fingers)
        finger = finger || std::find(f.q_indices.begin(), f.q_indices.end(), i) != f.q_indices.end();
    if (!finger) {
      EXPECT_EQ(q0[i], m.ZeroQ()[i]) << m.q_names()[i];
    }
  }
  // Named joints are set, the others keep their open-hands value; a mimic joint off its formula
  // becomes an override.
  const std::string arm = p.ArmChain(Side::kLeft).joint_names().front();
  int mimic = -1;
  for (int j = 0; j < m.num_joints() && mimic < 0; ++j)
    if (m.joint(j).is_mimic) mimic = j;
  ASSERT_GE(mimic, 0) << "PR2 has mimic finger joints";
  const std::string mimic_name = m.joint(mimic).name;
  const double mimic_value = m.JointValue(mimic, q0) + 0.1;
  const VecX q = p.ConfigurationFromJoints({{arm, 0.3}, {mimic_name, mimic_value}}, "test", &ov);
  for (int i = 0; i < m.num_q(); ++i) EXPECT_EQ(q[i], m.q_names()[i] == arm ? 0.3 : q0[i]) << m.q_names()[i];
  ASSERT_EQ(ov.size(), 1u);
  EXPECT_EQ(ov[0].joint, mimic);
  EXPECT_EQ(ov[0].value, mimic_value);
}

TEST(RobotProfileTest, JointMapWithAnUnknownJointIsOneErrorNamingIt) {
  const RobotProfile& p = testing::Armar3();
  const std::string arm = p.ArmChain(Side::kLeft).joint_names().front();
  JointOverrides ov;
  try {
    p.ConfigurationFromJoints({{arm, 0.1}, {"No_Such_Joint", 0.2}}, "render: database 'x.db', grasp 7", &ov);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "render: database 'x.db', grasp 7: stored joint 'No_Such_Joint' is not a "
                                     "moving joint of robot '" + p.name() + "'");
  }
  // A fixed joint is not a joint a map can set either.
  const RobotModel& m = p.model();
  int fixed = -1;
  for (int j = 0; j < m.num_joints() && fixed < 0; ++j)
    if (!m.joint(j).moves()) fixed = j;
  ASSERT_GE(fixed, 0);
  EXPECT_THROW(p.ConfigurationFromJoints({{m.joint(fixed).name, 0.0}}, "test", &ov), Error);
}

}  // namespace
}  // namespace bigrasp
