// bigrasp robot ...: inspect robot profiles.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "kinematics/robot_profile.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

std::string Join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

void PrintChain(std::ostream& os, const char* label, const Chain& chain) {
  os << "  " << label << ": " << chain.from_link() << " -> " << chain.to_link() << ", " << chain.dof()
     << " DoF: " << Join(chain.joint_names()) << "\n";
}

int RobotInfo(const std::string& profile_path) {
  const RobotProfile profile = RobotProfile::Load(profile_path);
  const RobotModel& model = profile.model();
  std::ostream& os = std::cout;
  os << "robot: " << profile.name() << "\n";
  os << "profile: " << profile.profile_path() << " (sha256 " << profile.profile_sha256() << ")\n";
  os << "urdf: " << profile.urdf_path() << " (sha256 " << profile.urdf_sha256() << ")\n";
  if (!profile.srdf_path().empty()) os << "srdf: " << profile.srdf_path() << "\n";
  os << "links: " << model.num_links() << ", joints: " << model.num_joints()
     << ", actuated DoF (q): " << model.num_q() << "\n";
  os << "base link: " << profile.base_link() << ", center of arms: " << profile.center_of_arms_link()
     << "\n";
  os << "joints (moving):\n";
  for (const Joint& j : model.joints()) {
    if (!j.moves()) continue;
    os << "  " << std::left << std::setw(28) << j.name << std::setw(11) << JointTypeName(j.type);
    const bool prismatic = j.type == JointType::kPrismatic;
    const double s = prismatic ? 1.0 : 180.0 / M_PI;
    os << "[" << std::fixed << std::setprecision(prismatic ? 4 : 2) << j.lower * s << ", "
       << j.upper * s << "] " << (prismatic ? "m" : "deg");
    if (j.is_mimic) {
      os << std::defaultfloat << "  mimic " << model.q_names()[j.q_index] << " * " << j.multiplier
         << " + " << j.offset;
    } else {
      os << "  q[" << j.q_index << "]";
    }
    os << std::defaultfloat << "\n";
  }
  os << "chains:\n";
  PrintChain(os, "arms (L -> R)", profile.ArmsChain());
  PrintChain(os, "base (B -> C)", profile.BaseChain());
  PrintChain(os, "left arm (C -> L)", profile.ArmChain(Side::kLeft));
  PrintChain(os, "right arm (C -> R)", profile.ArmChain(Side::kRight));
  os << "hands:\n";
  for (Side side : {Side::kLeft, Side::kRight}) {
    const HandSpec& h = profile.hand(side);
    os << "  " << SideName(side) << ": grasp frame on '" << h.grasp_link << "', "
       << h.fingers.size() << " fingers, " << h.links.size() << " links, max grasp radius "
       << h.max_grasp_radius << " m\n";
    for (const auto& f : h.fingers) os << "    " << f.name << ": " << Join(f.joints) << "\n";
  }
  os << "ignored collision pairs: " << profile.ignored_pairs().size() << "\n";
  const auto problems = profile.Check();
  if (!problems.empty()) {
    Fail("robot info '", profile_path, "': ", problems.size(), " check(s) failed: ",
         Join(problems, "; "));
  }
  os << "checks: ok (names exist, limits ordered, FK at zero finite, arms chain "
     << profile.ArmsChain().dof() << " DoF)\n";
  return 0;
}

}  // namespace

void RegisterRobotCommands(CLI::App& app) {
  CLI::App* robot = app.add_subcommand("robot", "Inspect robot profiles (URDF + JSON profile)");
  robot->require_subcommand(1);
  CLI::App* info = robot->add_subcommand(
      "info", "Print a profile's joints, chains, hands and ignored collision pairs and run its checks");
  auto profile = std::make_shared<std::string>();
  info->add_option("profile", *profile, "Robot profile JSON (e.g. data/robots/armar3/armar3.json)")
      ->required();
  info->callback([profile] { SetAction([profile] { return RobotInfo(*profile); }); });
}

}  // namespace bigrasp::tools
