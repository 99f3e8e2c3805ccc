// bigrasp robot ...: inspect robot profiles; draft a profile from a URDF (robot init).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "kinematics/robot_profile.h"
#include "robot_setup/profile_draft.h"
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
  PrintWarnings(profile.warnings());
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
       << (h.palm_only() ? std::string("palm-only (no fingers)") : std::to_string(h.fingers.size()) + " fingers")
       << ", " << h.links.size() << " links, max grasp radius " << h.max_grasp_radius << " m\n";
    for (const auto& f : h.fingers) os << "    " << f.name << ": " << Join(f.joints) << "\n";
    for (const auto& [jn, v] : h.held) os << "    held: " << jn << " = " << v << "\n";
  }
  os << "ignored collision pairs: " << profile.ignored_pairs().size() << "\n";
  for (const std::string& sk : profile.skipped()) os << "lenient: " << sk << "\n";
  const auto problems = profile.Check();
  if (!problems.empty()) {
    Fail("robot info '", profile_path, "': ", problems.size(), " check(s) failed: ",
         Join(problems, "; "));
  }
  os << "checks: ok (names exist, limits ordered, FK at zero finite, arms chain "
     << profile.ArmsChain().dof() << " DoF)\n";
  return 0;
}

int RobotInit(const RobotInitOptions& options) {
  const RobotInitResult r = DraftRobotProfile(options);
  std::ostream& os = std::cout;
  for (const std::string& line : r.report) os << line << "\n";
  for (const std::string& w : r.warnings) os << "warning: " << w << "\n";
  const CollisionSetupResult& c = r.collision;
  os << std::fixed << std::setprecision(1);
  os << "collision: " << c.num_geometry_links << " links with geometry, " << c.num_link_pairs << " pairs; disabled "
     << c.pairs.size() << ": Adjacent " << c.Count(DisableReason::kAdjacent) << ", Default "
     << c.Count(DisableReason::kDefault) << ", Always " << c.Count(DisableReason::kAlways) << ", Never "
     << c.Count(DisableReason::kNever) << (options.collision.never_colliding ? "" : " (--never-colliding off)")
     << ", kept from the SRDF " << c.Count(DisableReason::kKept) << "\n";
  os << "collision: " << c.num_samples << " random configurations (seed " << options.collision.seed << ") of the "
     << c.num_sampled_joints << " joints the planner moves (arms, hands, robot-pose chain; the others at zero), "
     << "Always = colliding in >= " << 100.0 * options.collision.always_share << "%; self-collision free: "
     << 100.0 * c.free_share_parent_child << "% with parent/child pairs skipped only, " << 100.0 * c.free_share_after
     << "% with the disabled pairs (same samples; " << 100.0 * c.free_share_after_hands_open
     << "% with the hands open)\n";
  for (const DisabledLinkPair& p : c.pairs) {
    if (p.reason != DisableReason::kDefault && p.reason != DisableReason::kAlways) continue;
    os << "  " << DisableReasonName(p.reason) << ": " << r.link_names[p.link_a] << " - " << r.link_names[p.link_b]
       << " (in collision in " << 100.0 * p.collision_share << "% of the samples)\n";
  }
  for (const DisabledLinkPair& p : c.posed_default) {
    os << "  not disabled (a collision of the default pose): " << r.link_names[p.link_a] << " - "
       << r.link_names[p.link_b] << " collide in the default configuration but in only " << 100.0 * p.collision_share
       << "% of the samples\n";
  }
  for (const DisabledLinkPair& p : c.cross_arm_default) {
    os << "  not disabled (across the arms): " << r.link_names[p.link_a] << " - " << r.link_names[p.link_b]
       << " collide in the default configuration (and in " << 100.0 * p.collision_share << "% of the samples)\n";
  }
  os << std::setprecision(2) << "timing: adjacent + default " << c.seconds_adjacent_default << " s, sampling "
     << c.seconds_sampling << " s\n";
  os << "wrote " << options.profile_path;
  if (!options.srdf_out.empty()) os << " and " << options.srdf_out;
  os << " (a draft: check it, then 'bigrasp robot info " << options.profile_path << "')\n";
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

  CLI::App* init = robot->add_subcommand(
      "init", "Draft a robot profile from a URDF (+ SRDF): arms, hands, grasp frames, disabled collision pairs "
              "(rules: docs/robot_setup.md)");
  auto opt = std::make_shared<RobotInitOptions>();
  auto arms = std::make_shared<std::string>();
  init->add_option("urdf", opt->urdf_path, "URDF file")->required();
  init->add_option("-o,--output", opt->profile_path, "Profile JSON to write")->required();
  init->add_option("--srdf", opt->srdf_path, "SRDF whose groups / end effectors name the arms and whose "
                                              "disable_collisions are kept");
  init->add_option("--srdf-out", opt->srdf_out, "Write the disabled collision pairs to this SRDF (named by the "
                                                 "profile's 'srdf') instead of the profile's ignore_pairs");
  init->add_option("--package-path", opt->package_paths, "Directory searched for package:// mesh URIs (repeatable)");
  init->add_option("--arms", *arms, "Two links LINK,LINK, one on each arm, to choose among more than two arm "
                                    "candidates");
  init->add_flag("--accept-guesses", opt->accept_guesses,
                 "Write the draft although some guesses are uncertain (marked CHECK in the JSON)");
  init->add_flag("--lenient", opt->lenient,
                 "Skip upstream defects with a warning, as MoveIt does (a <mimic> naming a missing joint, SRDF "
                 "elements naming missing links or joints); the profile records what was skipped");
  init->add_option("--samples", opt->collision.num_samples, "Random configurations for Always/Never pairs")
      ->capture_default_str();
  init->add_option("--always-share", opt->collision.always_share,
                   "A pair colliding in at least this share of the samples is disabled as Always")
      ->capture_default_str();
  init->add_flag("--never-colliding", opt->collision.never_colliding,
                 "Also disable pairs that collide in none of the samples (a heuristic; off by default)");
  init->add_option("--seed", opt->collision.seed, "Seed of the random configurations")->capture_default_str();
  init->callback([opt, arms] {
    SetAction([opt, arms] {
      RobotInitOptions o = *opt;
      if (!arms->empty()) {
        std::stringstream ss(*arms);
        std::string item;
        while (std::getline(ss, item, ',')) o.arm_links.push_back(item);
      }
      return RobotInit(o);
    });
  });
}

}  // namespace bigrasp::tools
