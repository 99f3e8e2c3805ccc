// Shared helpers of the kinematics tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/pose.h"
#include "kinematics/chain.h"
#include "kinematics/robot_profile.h"

namespace bigrasp::testing {

inline std::string Armar3Profile() {
  return std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
}
inline std::string Pr2Profile() { return std::string(BIGRASP_SOURCE_DIR) + "/tests/data/robots/pr2.json"; }
inline std::string YumiProfile() {
  return std::string(BIGRASP_SOURCE_DIR) + "/tests/data/robots/yumi.json";
}

/// Loaded once per test binary (URDF parsing of PR2 takes a while).
inline const RobotProfile& Armar3() {
  static const RobotProfile p = RobotProfile::Load(Armar3Profile());
  return p;
}
inline const RobotProfile& Pr2() {
  static const RobotProfile p = RobotProfile::Load(Pr2Profile());
  return p;
}
inline const RobotProfile& Yumi() {
  static const RobotProfile p = RobotProfile::Load(YumiProfile());
  return p;
}

/// A fresh scratch directory under the build tree, one per test: ctest runs the tests of a binary
/// in parallel processes, and two tests asking for the same name must not remove each other's files.
inline std::filesystem::path TempDir(const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string owner = test != nullptr ? std::string(test->test_suite_name()) + "." + test->name() : "no_test";
  const auto dir = std::filesystem::path(BIGRASP_BINARY_DIR) / "test_tmp" / "kinematics" / owner / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
  return path.string();
}

/// Central finite-difference Jacobian of ChainForward (rows: linear, angular; in A).
inline Mat6X FiniteDifferenceJacobian(const Chain& chain, const VecX& q, double h, ChainWorkspace& ws) {
  Mat6X J(6, chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    VecX qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Pose Xp = ChainForward(chain, qp, ws);
    const Pose Xm = ChainForward(chain, qm, ws);
    J.col(i).head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
    J.col(i).tail<3>() = RotationLog(Xp.linear() * Xm.linear().transpose()) / (2 * h);
  }
  return J;
}

}  // namespace bigrasp::testing
