// Shared helpers of the robot_setup tests: paths of the real robots, scratch directories, small
// generated "toy" URDFs with known structure, drafts computed once per test binary.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "kinematics/robot_profile.h"
#include "robot_setup/profile_draft.h"

namespace bigrasp::testing {

inline std::string Pr2Urdf() { return std::string(BIGRASP_SOURCE_DIR) + "/../shared/data/robots/pr2/pr2.urdf"; }
inline std::string YumiUrdf() { return std::string(BIGRASP_SOURCE_DIR) + "/../shared/data/robots/yumi/yumi.urdf"; }
inline std::string Armar3Urdf() { return std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.urdf"; }
inline std::string Armar3Srdf() { return std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.srdf"; }
inline std::string Armar3Profile() { return std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json"; }
inline std::string Pr2TestProfile() { return std::string(BIGRASP_SOURCE_DIR) + "/tests/data/robots/pr2.json"; }
inline std::string YumiTestProfile() { return std::string(BIGRASP_SOURCE_DIR) + "/tests/data/robots/yumi.json"; }

/// A fresh scratch directory under the build tree, one per test: ctest runs the tests of a binary
/// in parallel processes, and two tests asking for the same name must not remove each other's files.
inline std::filesystem::path TempDir(const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string owner = test != nullptr ? std::string(test->test_suite_name()) + "." + test->name() : "no_test";
  const auto dir = std::filesystem::path(BIGRASP_BINARY_DIR) / "test_tmp" / "robot_setup" / owner / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

/// The message of the bigrasp::Error thrown by f, or "" if none.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// Random configurations used by the tests that run the whole draft (fewer than the CLI default:
/// the Always rule needs >= 95% of them, which a few hundred already resolve for these robots).
constexpr int kTestSamples = 1000;

/// Drafts of the real robots, computed once per test binary, keyed by a name.
struct Draft {
  std::string profile_path;
  RobotInitResult result;
};
inline const Draft& DraftOf(const std::string& key, const std::string& urdf, const std::string& srdf = "",
                            const std::string& srdf_out_name = "") {
  static std::map<std::string, Draft> cache;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const auto dir = TempDir("draft_" + key);
  RobotInitOptions o;
  o.urdf_path = urdf;
  o.srdf_path = srdf;
  o.profile_path = (dir / (key + ".json")).string();
  if (!srdf_out_name.empty()) o.srdf_out = (dir / srdf_out_name).string();
  o.collision.num_samples = kTestSamples;
  Draft d{o.profile_path, DraftRobotProfile(o)};
  return cache.emplace(key, std::move(d)).first->second;
}

// ---- toy robots -------------------------------------------------------------------------------

/// One arm of a toy robot: `dof` revolute joints along +x from a shoulder at (x, y, z) on the
/// link `parent`, then a palm with a two-jaw gripper (jaw joint `jaw_type`: "prismatic" opening
/// along y, "continuous" rolling about x (cannot be classified), or "none": fixed jaws).
struct ToyArm {
  std::string prefix;  // name prefix, e.g. "l_"
  double x = 0.0, y = 0.0, z = 1.0;
  int dof = 7;
  std::string jaw_type = "prismatic";
  std::string parent = "torso";
};

inline std::string ToyBox(double sx, double sy, double sz, double cx) {
  std::ostringstream os;
  os << "<collision><origin xyz=\"" << cx << " 0 0\"/><geometry><box size=\"" << sx << " " << sy << " " << sz
     << "\"/></geometry></collision>";
  return os.str();
}

/// A URDF: base_link -> fixed torso (a box) -> the arms; `extra` is inserted verbatim.
inline std::string ToyUrdf(const std::vector<ToyArm>& arms, const std::string& extra = "") {
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<robot name=\"toy\">\n";
  u << "<link name=\"base_link\">" << ToyBox(0.3, 0.3, 0.1, 0) << "</link>\n";
  u << "<link name=\"torso\"><collision><origin xyz=\"-0.3 0 0.5\"/><geometry><box size=\"0.1 0.1 0.8\"/>"
       "</geometry></collision></link>\n";
  u << "<joint name=\"torso_joint\" type=\"fixed\"><parent link=\"base_link\"/><child link=\"torso\"/></joint>\n";
  const char* axes[] = {"0 0 1", "0 1 0", "1 0 0"};
  for (const ToyArm& a : arms) {
    const std::string p = a.prefix;
    std::string parent = a.parent;
    for (int i = 1; i <= a.dof; ++i) {
      const std::string link = p + "link" + std::to_string(i);
      u << "<link name=\"" << link << "\">" << ToyBox(0.08, 0.03, 0.03, 0.05) << "</link>\n";
      u << "<joint name=\"" << p << "joint" << i << "\" type=\"revolute\"><parent link=\"" << parent
        << "\"/><child link=\"" << link << "\"/><origin xyz=\"";
      if (i == 1) {
        u << a.x << " " << a.y << " " << a.z;
      } else {
        u << "0.1 0 0";
      }
      u << "\"/><axis xyz=\"" << axes[i % 3] << "\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
        << "</joint>\n";
      parent = link;
    }
    u << "<link name=\"" << p << "palm\">" << ToyBox(0.06, 0.08, 0.03, 0.03) << "</link>\n";
    u << "<joint name=\"" << p << "palm_joint\" type=\"fixed\"><parent link=\"" << parent << "\"/><child link=\"" << p
      << "palm\"/><origin xyz=\"0.1 0 0\"/></joint>\n";
    for (int side : {1, -1}) {
      const std::string jaw = p + (side > 0 ? "jaw_a" : "jaw_b");
      u << "<link name=\"" << jaw << "\">" << ToyBox(0.04, 0.01, 0.02, 0.02) << "</link>\n";
      const std::string type = a.jaw_type == "none" ? "fixed" : a.jaw_type;
      u << "<joint name=\"" << jaw << "_joint\" type=\"" << type << "\"><parent link=\"" << p << "palm\"/><child link=\""
        << jaw << "\"/><origin xyz=\"0.06 " << 0.02 * side << " 0\"/>";
      if (type == "prismatic") {
        u << "<axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"0.03\" effort=\"1\" velocity=\"1\"/>";
      } else if (type == "continuous") {
        u << "<axis xyz=\"1 0 0\"/>";
      }
      if (side < 0 && type != "fixed") u << "<mimic joint=\"" << p << "jaw_a_joint\" multiplier=\"-1\"/>";
      u << "</joint>\n";
    }
  }
  u << extra << "</robot>\n";
  return u.str();
}

}  // namespace bigrasp::testing
