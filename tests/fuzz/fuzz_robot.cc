// libFuzzer harness: robot loading, as `bigrasp robot info` / `robot check` / `plan` start:
// RobotProfile::Load (profile JSON -> URDF via urdfdom -> optional SRDF) -> Check() -> the three
// chains and FK of the open-hands configuration.
// Input: "URDF text" kSeparator "profile JSON" [kSeparator "SRDF text"]; the parts are written to
// robot.urdf, robot.json and robot.srdf in a per-process scratch folder (seed profiles name
// "robot.urdf" / "robot.srdf"). A bigrasp::Error is a clean rejection; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "fuzz/fuzz_util.h"
#include "kinematics/chain.h"
#include "kinematics/robot_profile.h"

namespace {
constexpr char kSeparator[] = "\n@@@@\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string sep(kSeparator);
  const size_t a = input.find(sep);
  if (a == std::string::npos) return 0;
  const size_t b = input.find(sep, a + sep.size());
  const std::string urdf = input.substr(0, a);
  const std::string profile = input.substr(a + sep.size(), b == std::string::npos ? std::string::npos : b - a - sep.size());
  const std::string& dir = bigrasp::fuzz::ScratchDir("robot");
  std::remove((dir + "/robot.srdf").c_str());
  bigrasp::fuzz::WriteFileOrDie(dir + "/robot.urdf", urdf);
  bigrasp::fuzz::WriteFileOrDie(dir + "/robot.json", profile);
  if (b != std::string::npos) bigrasp::fuzz::WriteFileOrDie(dir + "/robot.srdf", input.substr(b + sep.size()));
  try {
    const bigrasp::RobotProfile robot = bigrasp::RobotProfile::Load(dir + "/robot.json");
    (void)robot.Check();
    const bigrasp::VecX q = robot.OpenHandsQ();
    for (const bigrasp::Side side : {bigrasp::Side::kLeft, bigrasp::Side::kRight}) (void)robot.X_BG(side, q);
    // The chains `robot info` prints and `reach build` / `plan` sample, posed at mid-limits.
    for (const bigrasp::Chain& chain : {robot.ArmsChain(), robot.BaseChain(), robot.ArmChain(bigrasp::Side::kLeft),
                                        robot.ArmChain(bigrasp::Side::kRight)}) {
      bigrasp::ChainWorkspace ws(chain);
      (void)bigrasp::ChainForward(chain, chain.MidQ(), ws);
    }
  } catch (const bigrasp::Error& e) {
    bigrasp::fuzz::Rejected(e.what());  // a clean rejection: one line for the user, exit 1
  }
  return 0;
}
