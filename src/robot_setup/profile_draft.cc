#include "robot_setup/profile_draft.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/pose.h"
#include "kinematics/robot_model.h"
#include "robot_setup/arm_finder.h"
#include "robot_setup/hand_analysis.h"
#include "robot_setup/link_geometry.h"
#include "robot_setup/srdf.h"

namespace bigrasp {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

// Decimal places written for lengths / angles (0.1 um, 1 urad) and for max_grasp_radius (0.1 mm).
constexpr double kRound = 1e7;
constexpr double kRadiusRound = 1e4;
double Rounded(double v, double scale = kRound) {
  const double r = std::round(v * scale) / scale;
  return r == 0.0 ? 0.0 : r;  // no "-0"
}

constexpr size_t kMaxListed = 12;  // items an error line lists

// The items joined by sep; past max_items, "... and N more" (an error line stays one readable line
// for a URDF with thousands of chains).
std::string Join(const std::vector<std::string>& v, const char* sep = ", ",
                 size_t max_items = std::numeric_limits<size_t>::max()) {
  std::string out;
  for (size_t i = 0; i < v.size() && i < max_items; ++i) out += (i ? sep : "") + v[i];
  if (v.size() > max_items) out += std::string(sep) + "... and " + std::to_string(v.size() - max_items) + " more";
  return out;
}

int Lca(const RobotModel& model, int a, int b) {
  std::set<int> up;
  for (int k = a; k >= 0; k = model.link(k).parent_link) up.insert(k);
  for (int k = b; k >= 0; k = model.link(k).parent_link) {
    if (up.count(k)) return k;
  }
  return 0;
}

bool OnArm(const RobotModel& model, const ArmCandidate& c, int link) {
  // The chain (root .. hand) or anything below the hand.
  for (int k = link; k >= 0; k = model.link(k).parent_link) {
    if (k == c.hand_link) return true;
  }
  for (int k : model.LinkPath(c.root_link, c.hand_link)) {
    if (k == link) return true;
  }
  return false;
}

// Arms named by an SRDF: end effectors' parent links (preferred) or single-chain groups of arm
// DoF. Returns candidates built along the tree paths; empty if the SRDF names none.
std::vector<ArmCandidate> ArmsFromSrdf(const RobotModel& model, const Srdf& srdf, int min_dof, int max_dof,
                                       std::vector<std::string>* report) {
  struct Named {
    std::string what;
    int tip;
    int base;  // chain base link, -1 if unknown
  };
  std::vector<Named> named;
  auto chain_of = [&](const std::string& group) -> const SrdfChain* {
    const SrdfGroup* g = srdf.FindGroup(group);
    return g && g->chains.size() == 1 ? &g->chains.front() : nullptr;
  };
  auto need_link = [&](const std::string& name, const std::string& what) {
    const int k = model.FindLink(name);
    if (k < 0) Fail("read srdf '", srdf.path, "': ", what, " names link '", name, "' which is not in the URDF");
    return k;
  };
  for (const SrdfEndEffector& e : srdf.end_effectors) {
    const SrdfChain* ch = e.parent_group.empty() ? nullptr : chain_of(e.parent_group);
    named.push_back({"end effector '" + e.name + "'", need_link(e.parent_link, "end effector '" + e.name + "'"),
                     ch ? need_link(ch->base_link, "group '" + e.parent_group + "'") : -1});
  }
  if (named.empty()) {
    for (const SrdfGroup& g : srdf.groups) {
      if (g.chains.size() != 1) continue;
      const int base = need_link(g.chains[0].base_link, "group '" + g.name + "'");
      const int tip = need_link(g.chains[0].tip_link, "group '" + g.name + "'");
      int dof = 0;
      for (int k : model.LinkPath(base, tip)) {
        const Link& l = model.link(k);
        if (k != base && l.parent_joint >= 0 && model.joint(l.parent_joint).actuated()) ++dof;
      }
      if (dof >= min_dof && dof <= max_dof) named.push_back({"group '" + g.name + "'", tip, base});
    }
  }
  if (named.empty()) return {};
  if (named.size() != 2) {
    std::vector<std::string> what;
    for (const Named& n : named) what.push_back(n.what + " at '" + model.link(n.tip).name + "'");
    Fail("read srdf '", srdf.path, "': names ", named.size(), " arms (", Join(what),
         "); need exactly two (pass --arms LINK,LINK to choose among the URDF tree's arm candidates instead)");
  }
  const int center = Lca(model, named[0].tip, named[1].tip);
  std::vector<ArmCandidate> arms;
  for (const Named& n : named) {
    ArmCandidate c;
    c.branch_link = center;
    const std::vector<int> path = model.LinkPath(center, n.tip);
    if (path.size() < 2) Fail("read srdf '", srdf.path, "': ", n.what, " tip '", model.link(n.tip).name,
                              "' is the common ancestor of both arms");
    c.root_link = path[1];
    c.tip_link = c.hand_link = n.tip;
    c.last_joint_link = n.tip;
    for (size_t i = 1; i < path.size(); ++i) {
      const Joint& j = model.joint(model.link(path[i]).parent_joint);
      if (j.actuated()) c.joints.push_back(model.link(path[i]).parent_joint);
    }
    report->push_back("arm from the SRDF's " + n.what + ": " + c.Describe(model) +
                      (n.base >= 0 ? " (group chain base '" + model.link(n.base).name + "')" : ""));
    arms.push_back(std::move(c));
  }
  return arms;
}

std::string Rel(const fs::path& target, const fs::path& dir) {
  return fs::relative(fs::absolute(target).lexically_normal(), dir).generic_string();
}

}  // namespace

RobotInitResult DraftRobotProfile(const RobotInitOptions& opt) {
  const std::string what = "robot init '" + opt.urdf_path + "'";
  std::error_code ec;
  if (opt.urdf_path.empty() || !fs::is_regular_file(opt.urdf_path, ec)) Fail(what, ": URDF file not found");
  if (opt.profile_path.empty()) Fail(what, ": no output profile given (-o PROFILE)");
  const fs::path out_dir = fs::absolute(opt.profile_path).parent_path();
  if (!fs::is_directory(out_dir, ec)) Fail(what, ": output directory '", out_dir.string(), "' does not exist");
  if (!opt.srdf_out.empty() && !fs::is_directory(fs::absolute(opt.srdf_out).parent_path(), ec)) {
    Fail(what, ": output directory of --srdf-out '", opt.srdf_out, "' does not exist");
  }
  if (!opt.arm_links.empty() && opt.arm_links.size() != 2) {
    Fail(what, ": --arms needs exactly two link names (one on each arm), got ", opt.arm_links.size());
  }
  if (opt.collision.num_samples < 0 || !(opt.collision.always_share > 0.0 && opt.collision.always_share <= 1.0)) {
    Fail(what, ": --samples must be >= 0 and --always-share in (0, 1]");
  }

  RobotInitResult result;
  std::vector<std::string>& report = result.report;
  std::vector<std::string> uncertain;  // guesses that need --accept-guesses

  const RobotModel model = RobotModel::LoadUrdf(opt.urdf_path, opt.package_paths);
  Srdf srdf;
  if (!opt.srdf_path.empty()) srdf = ReadSrdf(opt.srdf_path);
  const LinkGeometry geometry(model);
  report.push_back("robot '" + model.name() + "': " + std::to_string(model.num_links()) + " links, " +
                   std::to_string(model.num_q()) + " actuated joints; base_link = URDF root '" +
                   model.link(0).name + "'");

  // ---- arms ----------------------------------------------------------------------------------
  std::vector<ArmCandidate> arms;
  if (!opt.srdf_path.empty() && !opt.arm_links.empty()) {
    report.push_back("--arms given: arms chosen among the URDF tree's candidates, not from the SRDF");
  } else if (!opt.srdf_path.empty()) {
    arms = ArmsFromSrdf(model, srdf, opt.min_arm_dof, opt.max_arm_dof, &report);
    if (arms.empty()) report.push_back("SRDF '" + opt.srdf_path + "' names no arm (no end effector, no single-chain "
                                       "group of arm DoF): arms found from the URDF tree");
  }
  if (arms.empty()) {
    const ArmSearch search = FindArmCandidates(model, opt.min_arm_dof, opt.max_arm_dof);
    std::vector<ArmCandidate> chosen = search.arms;
    std::vector<std::string> names;
    for (const ArmCandidate& c : search.arms) names.push_back(c.Describe(model));
    if (!opt.arm_links.empty()) {
      chosen.clear();
      for (const std::string& ln : opt.arm_links) {
        const int k = model.FindLink(ln);
        if (k < 0) Fail(what, ": --arms names link '", ln, "' which is not in the URDF");
        const ArmCandidate* match = nullptr;
        for (const ArmCandidate& c : search.arms) {
          if (OnArm(model, c, k)) match = &c;
        }
        if (!match) {
          Fail(what, ": --arms link '", ln, "' is on none of the arm candidates (", Join(names, "; ", kMaxListed),
               ")");
        }
        chosen.push_back(*match);
      }
      if (chosen[0].root_link == chosen[1].root_link) Fail(what, ": both --arms links are on the same arm");
    } else if (search.arms.size() != 2) {
      std::ostringstream os;
      os << what << ": found " << search.arms.size() << " arm candidates (serial chains of " << opt.min_arm_dof << "-"
         << opt.max_arm_dof << " DoF that leave a common link and end in a hand whose moving joints branch)";
      if (!names.empty()) os << ": " << Join(names, "; ", kMaxListed);
      if (search.arms.size() > 2) os << "; pass --arms LINK,LINK (one link on each arm) to choose";
      if (search.arms.size() < 2 && !search.rejected.empty()) {
        os << "; other chains: " << Join(search.rejected, "; ", kMaxListed);
      }
      if (search.arms.size() < 2) os << "; a two-armed robot needs two (or give an SRDF with arm groups)";
      throw Error(os.str());
    }
    arms = chosen;
    for (const ArmCandidate& c : arms) report.push_back("arm candidate: " + c.Describe(model));
  }
  int center = arms[0].branch_link;
  if (arms[0].branch_link != arms[1].branch_link) {
    center = Lca(model, arms[0].root_link, arms[1].root_link);
    const std::string msg = "the two arms leave different links ('" + model.link(arms[0].branch_link).name + "', '" +
                            model.link(arms[1].branch_link).name + "'); Center of Arms = their common ancestor '" +
                            model.link(center).name + "'";
    uncertain.push_back(msg);
  }
  report.push_back("center_of_arms_link = '" + model.link(center).name + "' (where the arm chains meet)");
  const SideDecision sides = DecideSides(model, arms[0], arms[1]);
  report.push_back("left/right: " + sides.decision + "; " + sides.names_cue + "; " + sides.geometry_cue);
  if (!sides.certain) uncertain.push_back("left/right: " + sides.decision);
  const ArmCandidate* arm_of[2] = {&arms[sides.left], &arms[sides.right]};

  // ---- hands ---------------------------------------------------------------------------------
  const VecX q_zero = model.ZeroQ();
  HandGuess hands[2];
  for (int s = 0; s < 2; ++s) {
    const char* side = s == 0 ? "left" : "right";
    const ArmCandidate& arm = *arm_of[s];
    report.push_back(std::string(side) + " arm: root_link '" + model.link(arm.root_link).name + "', tip_link '" +
                     model.link(arm.tip_link).name + "' (" + std::to_string(arm.joints.size()) + " DoF)");
    hands[s] = AnalyseHand(model, geometry, arm.tip_link, q_zero);
    const HandGuess& h = hands[s];
    for (const std::string& n : h.notes) report.push_back(std::string(side) + " hand: " + n);
    for (const FingerGuess& f : h.fingers) {
      std::ostringstream os;
      os << side << " hand: finger '" << f.name << "': joints";
      for (size_t i = 0; i < f.joints.size(); ++i) {
        os << " " << model.joint(f.joints[i]).name << " [open " << f.open[i] << ", closed " << f.closed[i] << "]";
      }
      report.push_back(os.str());
    }
    if (!h.mimic_joints.empty()) {
      std::vector<std::string> m;
      for (int j : h.mimic_joints) m.push_back(model.joint(j).name);
      report.push_back(std::string(side) + " hand: mimic joints (follow their masters, not listed): " + Join(m));
    }
    // Structural problems cannot be accepted; unclassifiable joints can.
    if (h.fingers.empty() || h.fingertip_links.empty()) {
      Fail(what, ": ", side, " ", h.problems.empty() ? "hand has no finger" : h.problems.front());
    }
    for (const std::string& p : h.problems) uncertain.push_back(std::string(side) + " hand: " + p);
  }
  if (!uncertain.empty() && !opt.accept_guesses) {
    Fail(what, ": ", uncertain.size(), " uncertain guess(es): ", Join(uncertain, "; "),
         "; pass --accept-guesses to write the draft with them marked 'CHECK'");
  }
  for (const std::string& u : uncertain) result.warnings.push_back("accepted guess, marked CHECK: " + u);

  // ---- collision pairs -----------------------------------------------------------------------
  CollisionSetupRobot setup;
  setup.q_default = q_zero;
  for (const HandGuess& h : hands) {
    for (const FingerGuess& f : h.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) {
        setup.q_default[model.joint(f.joints[i]).q_index] = f.open[i];
        setup.open_hands.emplace_back(model.joint(f.joints[i]).q_index, f.open[i]);
      }
    }
  }
  for (const SrdfDisabledPair& p : srdf.disabled_pairs) {
    const int a = model.FindLink(p.link1), b = model.FindLink(p.link2);
    if (a < 0 || b < 0) {
      Fail("read srdf '", opt.srdf_path, "': <disable_collisions> names link '", a < 0 ? p.link1 : p.link2,
           "' which is not in the URDF");
    }
    setup.kept.emplace_back(a, b);
  }
  setup.arm_of_link.assign(model.num_links(), -1);
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < model.num_links(); ++k) {
      for (int a = k; a >= 0; a = model.link(a).parent_link) {
        if (a == arm_of[s]->root_link) setup.arm_of_link[k] = s;
      }
    }
  }
  result.collision = ComputeDisabledPairs(model, geometry, setup, opt.collision);
  if (!result.collision.cross_arm_default.empty()) {
    result.warnings.push_back("the default configuration (zero, hands open) has the arms in collision (" +
                              std::to_string(result.collision.cross_arm_default.size()) +
                              " pairs across the arms); these pairs stay checked");
  }
  for (const Link& l : model.links()) result.link_names.push_back(l.name);

  // ---- the profile ---------------------------------------------------------------------------
  ojson j;
  j["name"] = model.name() + (sides.certain ? "" : " (CHECK left/right)");
  j["urdf"] = Rel(opt.urdf_path, out_dir);
  if (!opt.package_paths.empty()) {
    ojson pp = ojson::array();
    for (const std::string& p : opt.package_paths) pp.push_back(Rel(p, out_dir));
    j["package_paths"] = pp;
  }
  if (!opt.srdf_out.empty()) {
    j["srdf"] = Rel(opt.srdf_out, out_dir);
  } else if (!opt.srdf_path.empty()) {
    j["srdf"] = Rel(opt.srdf_path, out_dir);
  }
  j["base_link"] = model.link(0).name;
  j["center_of_arms_link"] = model.link(center).name;
  for (int s = 0; s < 2; ++s) {
    const char* side = s == 0 ? "left" : "right";
    j["arms"][side] = {{"root_link", model.link(arm_of[s]->root_link).name},
                       {"tip_link", model.link(arm_of[s]->tip_link).name}};
  }
  for (int s = 0; s < 2; ++s) {
    const char* side = s == 0 ? "left" : "right";
    const HandGuess& h = hands[s];
    const Vec3 xyz = h.X_TG.translation();
    const Vec3 rpy = RpyFromRotation(h.X_TG.linear());
    ojson hand;
    hand["grasp_frame"] = {{"link", model.link(h.tip_link).name},
                           {"xyz", {Rounded(xyz.x()), Rounded(xyz.y()), Rounded(xyz.z())}},
                           {"rpy", {Rounded(rpy.x()), Rounded(rpy.y()), Rounded(rpy.z())}}};
    ojson fingers = ojson::array();
    for (const FingerGuess& f : h.fingers) {
      ojson fj;
      fj["name"] = f.certain ? f.name : f.name + " (CHECK open/closed)";
      ojson joints = ojson::array(), open = ojson::array(), closed = ojson::array();
      for (size_t i = 0; i < f.joints.size(); ++i) {
        joints.push_back(model.joint(f.joints[i]).name);
        open.push_back(f.open[i]);  // joint limits, exactly (rounding could leave the limits)
        closed.push_back(f.closed[i]);
      }
      fj["joints"] = joints;
      fj["open"] = open;
      fj["closed"] = closed;
      fingers.push_back(fj);
    }
    hand["fingers"] = fingers;
    ojson links = ojson::array();
    for (int k : h.links) links.push_back(model.link(k).name);
    hand["links"] = links;
    hand["max_grasp_radius"] = std::max(1.0 / kRadiusRound, std::floor(h.max_grasp_radius * kRadiusRound) / kRadiusRound);
    j["hands"][side] = hand;
  }
  // Pairs: parent/child pairs are covered by ignore_adjacent, the input SRDF's pairs by "srdf".
  ojson ignore = ojson::array();
  std::vector<SrdfDisabledPair> srdf_pairs;
  for (const DisabledLinkPair& p : result.collision.pairs) {
    if (p.reason == DisableReason::kKept) continue;
    const std::string a = model.link(p.link_a).name, b = model.link(p.link_b).name;
    if (!opt.srdf_out.empty()) {
      srdf_pairs.push_back({a, b, DisableReasonName(p.reason)});
    } else if (!model.AreAdjacent(p.link_a, p.link_b)) {
      ignore.push_back({a, b});
    }
  }
  j["collision"] = {{"ignore_adjacent", true}, {"ignore_pairs", ignore}};

  // ---- write ---------------------------------------------------------------------------------
  if (!opt.srdf_out.empty()) WriteSrdf(opt.srdf_out, model.name(), srdf_pairs, opt.srdf_path);
  result.profile_json = j.dump(2) + "\n";
  std::ofstream out(opt.profile_path, std::ios::binary);
  out << result.profile_json;
  if (!out) Fail(what, ": cannot write profile '", opt.profile_path, "'");
  return result;
}

}  // namespace bigrasp
