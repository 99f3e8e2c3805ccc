#include "robot_setup/profile_draft.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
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

// An arm named by the SRDF: an end effector's parent link, or a group's chain / serial joint list.
struct SrdfArm {
  std::string what;   // "end effector 'l_hand'" / "group 'l_arm'"
  int tip = -1;       // the link the hand hangs from
  int base = -1;      // the chain's base link, -1 if unknown
  std::string foot;   // FootCue, "" if not a foot
};

// The links of a serial joint list, base (the first joint's parent) and tip (the last joint's
// child), if the joints lie on one root-to-leaf path; false otherwise.
bool SerialJoints(const RobotModel& model, const std::vector<int>& joints, int* base, int* tip) {
  std::vector<int> js = joints;
  std::sort(js.begin(), js.end());  // tree order: parents first
  for (size_t i = 1; i < js.size(); ++i) {
    bool below = false;
    for (int k = model.joint(js[i]).parent_link; k >= 0 && !below; k = model.link(k).parent_link) {
      below = k == model.joint(js[i - 1]).child_link;
    }
    if (!below) return false;
  }
  *base = model.joint(js.front()).parent_link;
  *tip = model.joint(js.back()).child_link;
  return true;
}

bool MovesBelow(const RobotModel& model, int link) {
  for (int j : model.link(link).child_joints) {
    if (model.joint(j).moves() || MovesBelow(model, model.joint(j).child_link)) return true;
  }
  return false;
}

// Arms named by an SRDF (docs/robot_setup.md, "Arms"): end effectors that are not feet, else
// groups with one chain or a serial joint list of arm DoF that are not feet. Returns the two
// candidates built along the tree paths, or empty (with the reason in the report) when the SRDF
// does not name exactly two; the caller then falls back to the URDF tree.
std::vector<ArmCandidate> ArmsFromSrdf(const RobotModel& model, const LinkGeometry& geometry, const Srdf& srdf,
                                       int min_dof, int max_dof, bool lenient, std::vector<std::string>* report,
                                       std::vector<std::string>* skipped) {
  auto find_link = [&](const std::string& name, const std::string& what) {
    const int k = model.FindLink(name);
    if (k >= 0) return k;
    const std::string msg = "read srdf '" + srdf.path + "': " + what + " names link '" + name + "' which is not in the URDF";
    if (!lenient) throw Error(msg + " (--lenient skips it)");
    skipped->push_back(msg + ": skipped");
    return -1;
  };
  auto dof_between = [&](int base, int tip) {
    int dof = 0;
    for (int k : model.LinkPath(base, tip)) {
      const Link& l = model.link(k);
      if (k != base && l.parent_joint >= 0 && model.joint(l.parent_joint).actuated()) ++dof;
    }
    return dof;
  };
  auto foot_of = [&](int base, int tip, const std::vector<std::string>& names) {
    return FootCue(model, geometry, base >= 0 ? model.LinkPath(base, tip) : std::vector<int>{tip}, tip,
                   !MovesBelow(model, tip), names);
  };
  auto pick = [&](const std::vector<SrdfArm>& all, const char* kind) -> std::vector<SrdfArm> {
    std::vector<SrdfArm> arms;
    for (const SrdfArm& a : all) {
      if (!a.foot.empty()) {
        report->push_back("SRDF " + a.what + " at '" + model.link(a.tip).name + "' is a foot (" + a.foot +
                          "): not an arm");
        continue;
      }
      bool dup = false;
      for (const SrdfArm& b : arms) dup = dup || b.tip == a.tip;
      if (!dup) arms.push_back(a);
    }
    if (arms.size() > 2) {
      // Several: those whose names say arm / hand / gripper, if that leaves two.
      std::vector<SrdfArm> named;
      for (const SrdfArm& a : arms) {
        std::string lower = a.what;
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
        if (lower.find("arm") != std::string::npos || lower.find("hand") != std::string::npos ||
            lower.find("gripper") != std::string::npos) {
          named.push_back(a);
        }
      }
      if (named.size() == 2) arms = named;
    }
    if (arms.size() != 2 && !arms.empty()) {
      std::vector<std::string> what;
      for (const SrdfArm& a : arms) what.push_back(a.what + " at '" + model.link(a.tip).name + "'");
      report->push_back("SRDF " + std::string(kind) + " name " + std::to_string(arms.size()) + " arms (" +
                        Join(what, ", ", kMaxListed) + "), not two");
      arms.clear();
    }
    return arms;
  };

  std::vector<SrdfArm> from_ee;
  for (const SrdfEndEffector& e : srdf.end_effectors) {
    const int tip = find_link(e.parent_link, "end effector '" + e.name + "'");
    if (tip < 0) continue;
    int base = -1;
    if (const SrdfGroup* g = e.parent_group.empty() ? nullptr : srdf.FindGroup(e.parent_group)) {
      if (g->chains.size() == 1) base = model.FindLink(g->chains[0].base_link);
    }
    from_ee.push_back({"end effector '" + e.name + "'", tip, base, foot_of(base, tip, {e.name, e.group, e.parent_group})});
  }
  std::vector<SrdfArm> arms = pick(from_ee, "end effectors");
  if (arms.empty()) {
    std::vector<SrdfArm> from_groups;
    for (const SrdfGroup& g : srdf.groups) {
      int base = -1, tip = -1;
      if (g.chains.size() == 1) {
        base = find_link(g.chains[0].base_link, "group '" + g.name + "'");
        tip = find_link(g.chains[0].tip_link, "group '" + g.name + "'");
        if (base < 0 || tip < 0) continue;
      } else if (g.chains.empty() && !g.joints.empty()) {
        std::vector<int> js;
        bool ok = true;
        for (const std::string& jn : g.joints) {
          const int j = model.FindJoint(jn);
          if (j < 0) {
            const std::string msg = "read srdf '" + srdf.path + "': group '" + g.name + "' names joint '" + jn +
                                    "' which is not in the URDF";
            if (!lenient) throw Error(msg + " (--lenient skips it)");
            skipped->push_back(msg + ": group skipped");
            ok = false;
            break;
          }
          if (model.joint(j).moves()) js.push_back(j);
        }
        if (!ok || js.empty() || !SerialJoints(model, js, &base, &tip)) continue;
      } else {
        continue;  // subgroups only, or several chains
      }
      const int dof = dof_between(base, tip);
      if (dof < min_dof || dof > max_dof) continue;
      from_groups.push_back({"group '" + g.name + "'", tip, base, foot_of(base, tip, {g.name})});
    }
    arms = pick(from_groups, "groups");
  }
  if (arms.empty()) return {};
  const int center = Lca(model, arms[0].tip, arms[1].tip);
  std::vector<ArmCandidate> out;
  for (const SrdfArm& n : arms) {
    ArmCandidate c;
    c.branch_link = center;
    const std::vector<int> path = model.LinkPath(center, n.tip);
    if (path.size() < 2) {
      Fail("read srdf '", srdf.path, "': ", n.what, " tip '", model.link(n.tip).name,
           "' is the common ancestor of both arms");
    }
    c.root_link = path[1];
    c.tip_link = c.hand_link = n.tip;
    c.last_joint_link = n.tip;
    c.palm_only = !MovesBelow(model, n.tip);
    for (size_t i = 1; i < path.size(); ++i) {
      const Joint& j = model.joint(model.link(path[i]).parent_joint);
      if (j.actuated()) c.joints.push_back(model.link(path[i]).parent_joint);
    }
    report->push_back("arm from the SRDF's " + n.what + ": " + c.Describe(model) +
                      (n.base >= 0 ? " (chain base '" + model.link(n.base).name + "')" : ""));
    out.push_back(std::move(c));
  }
  return out;
}

std::string Rel(const fs::path& target, const fs::path& dir) {
  return fs::relative(fs::absolute(target).lexically_normal(), dir).generic_string();
}

void CheckOptions(const RobotInitOptions& opt, const std::string& what) {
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
  for (const std::string& p : opt.package_paths) {
    if (!fs::is_directory(p, ec)) Fail(what, ": --package-path '", p, "' is not a directory");
  }
}

std::string DescribeCandidate(const RobotModel& model, const ArmCandidate& c) {
  std::string d = c.Describe(model);
  if (c.palm_only) d += ", palm-only (no finger joint)";
  if (!c.foot.empty()) d += ", a foot: " + c.foot;
  return d;
}

// The two arms from the URDF tree (docs/robot_setup.md, "Arms"): --arms chooses among all
// candidates; otherwise feet are never arms when others exist, and two fingered arms win over
// palm-only chains.
std::vector<ArmCandidate> ArmsFromTree(const RobotModel& model, const LinkGeometry& geometry,
                                       const RobotInitOptions& opt, const std::string& what,
                                       std::vector<std::string>* report) {
  const ArmSearch search = FindArmCandidates(model, opt.min_arm_dof, opt.max_arm_dof, &geometry);
  std::vector<std::string> names;
  for (const ArmCandidate& c : search.arms) names.push_back(DescribeCandidate(model, c));
  std::vector<ArmCandidate> chosen;
  if (!opt.arm_links.empty()) {
    for (const std::string& ln : opt.arm_links) {
      const int k = model.FindLink(ln);
      if (k < 0) Fail(what, ": --arms names link '", ln, "' which is not in the URDF");
      const ArmCandidate* match = nullptr;
      for (const ArmCandidate& c : search.arms) {
        if (OnArm(model, c, k)) match = &c;
      }
      if (!match) {
        Fail(what, ": --arms link '", ln, "' is on none of the arm candidates (", Join(names, "; ", kMaxListed), ")");
      }
      chosen.push_back(*match);
    }
    if (chosen[0].root_link == chosen[1].root_link) Fail(what, ": both --arms links are on the same arm");
  } else {
    std::vector<ArmCandidate> fingered, any;
    for (const ArmCandidate& c : search.arms) {
      if (!c.foot.empty()) continue;
      any.push_back(c);
      if (!c.palm_only) fingered.push_back(c);
    }
    for (const ArmCandidate& c : search.arms) {
      if (!c.foot.empty()) report->push_back("not an arm: " + DescribeCandidate(model, c));
    }
    if (fingered.size() == 2) {
      chosen = fingered;
      if (any.size() > 2) report->push_back("the two chains ending in fingered hands are the arms (palm-only chains left out)");
    } else if (any.size() == 2) {
      chosen = any;
    } else {
      std::ostringstream os;
      os << what << ": found " << any.size() << " arm candidates (serial chains of " << opt.min_arm_dof << "-"
         << opt.max_arm_dof << " DoF that leave a common link and end in a hand or a palm, feet left out)";
      if (!names.empty()) os << ": " << Join(names, "; ", kMaxListed);
      if (any.size() > 2) os << "; pass --arms LINK,LINK (one link on each arm) to choose";
      if (any.size() < 2 && !search.rejected.empty()) os << "; other chains: " << Join(search.rejected, "; ", kMaxListed);
      if (any.size() < 2) os << "; a two-armed robot needs two (or give an SRDF with arm groups)";
      throw Error(os.str());
    }
  }
  for (const ArmCandidate& c : chosen) report->push_back("arm candidate: " + DescribeCandidate(model, c));
  return chosen;
}

// Actuated joints on the tree path from `from` down to `to`.
std::vector<int> PathQ(const RobotModel& model, int from, int to) {
  std::vector<int> out;
  for (int k : model.LinkPath(from, to)) {
    const Link& l = model.link(k);
    if (k != from && l.parent_joint >= 0 && model.joint(l.parent_joint).actuated()) {
      out.push_back(model.joint(l.parent_joint).q_index);
    }
  }
  return out;
}

// The two arms, left and right, and the Center of Arms (docs/robot_setup.md, "Arms").
struct DraftArms {
  ArmCandidate side[2];  // left, right
  int center = 0;
  SideDecision sides;
};

DraftArms ChooseArms(const RobotModel& model, const LinkGeometry& geometry, const Srdf& srdf,
                     const RobotInitOptions& opt, const std::string& what, std::vector<std::string>* report,
                     std::vector<std::string>* uncertain, std::vector<std::string>* skipped) {
  std::vector<ArmCandidate> arms;
  if (!opt.srdf_path.empty() && !opt.arm_links.empty()) {
    report->push_back("--arms given: arms chosen among the URDF tree's candidates, not from the SRDF");
  } else if (!opt.srdf_path.empty()) {
    arms = ArmsFromSrdf(model, geometry, srdf, opt.min_arm_dof, opt.max_arm_dof, opt.lenient, report, skipped);
    if (arms.empty()) {
      report->push_back("SRDF '" + opt.srdf_path + "' names no two arms (end effectors or single-chain / serial "
                        "joint-list groups of arm DoF that are not feet): arms found from the URDF tree");
    }
  }
  if (arms.empty()) arms = ArmsFromTree(model, geometry, opt, what, report);
  DraftArms out;
  out.center = arms[0].branch_link;
  if (arms[0].branch_link != arms[1].branch_link) {
    out.center = Lca(model, arms[0].root_link, arms[1].root_link);
    uncertain->push_back("the two arms leave different links ('" + model.link(arms[0].branch_link).name + "', '" +
                         model.link(arms[1].branch_link).name + "'); Center of Arms = their common ancestor '" +
                         model.link(out.center).name + "'");
  }
  report->push_back("center_of_arms_link = '" + model.link(out.center).name + "' (where the arm chains meet)");
  out.sides = DecideSides(model, arms[0], arms[1]);
  report->push_back("left/right: " + out.sides.decision + "; " + out.sides.names_cue + "; " + out.sides.geometry_cue);
  if (!out.sides.certain) uncertain->push_back("left/right: " + out.sides.decision);
  out.side[0] = arms[out.sides.left];
  out.side[1] = arms[out.sides.right];
  return out;
}

// Each hand analysed and reported (docs/robot_setup.md, "Hands"); a structural problem fails.
void AnalyseHands(const RobotModel& model, const LinkGeometry& geometry, const DraftArms& arms,
                  const std::string& what, std::vector<std::string>* report, std::vector<std::string>* uncertain,
                  HandGuess hands[2]) {
  const VecX q_zero = model.ZeroQ();
  const std::vector<Pose> X_BK_zero = model.ForwardKinematics(q_zero);
  for (int s = 0; s < 2; ++s) {
    const char* side = s == 0 ? "left" : "right";
    const ArmCandidate& arm = arms.side[s];
    report->push_back(std::string(side) + " arm: root_link '" + model.link(arm.root_link).name + "', tip_link '" +
                      model.link(arm.tip_link).name + "' (" + std::to_string(arm.joints.size()) + " DoF)");
    const Vec3 other_B = X_BK_zero[arms.side[1 - s].tip_link].translation();
    hands[s] = AnalyseHand(model, geometry, arm.tip_link, q_zero, other_B);
    const HandGuess& h = hands[s];
    for (const std::string& n : h.notes) report->push_back(std::string(side) + " hand: " + n);
    for (const FingerGuess& f : h.fingers) {
      std::ostringstream os;
      os << side << " hand: finger '" << f.name << "': joints";
      for (size_t i = 0; i < f.joints.size(); ++i) {
        os << " " << model.joint(f.joints[i]).name << " [open " << f.open[i] << ", closed " << f.closed[i] << "]";
      }
      report->push_back(os.str());
    }
    for (const auto& [j, v] : h.held) {
      report->push_back(std::string(side) + " hand: held joint '" + model.joint(j).name + "' = " + std::to_string(v));
    }
    if (!h.mimic_joints.empty()) {
      std::vector<std::string> m;
      for (int j : h.mimic_joints) m.push_back(model.joint(j).name);
      report->push_back(std::string(side) + " hand: mimic joints (follow their masters, not listed): " + Join(m));
    }
    // Structural problems cannot be accepted; unclassifiable joints can.
    const bool structural = h.palm_only ? h.max_grasp_radius <= 0.0 : (h.fingers.empty() || h.fingertip_links.empty());
    if (structural) Fail(what, ": ", side, " ", h.problems.empty() ? "hand has no finger" : h.problems.front());
    for (const std::string& p : h.problems) uncertain->push_back(std::string(side) + " hand: " + p);
  }
}

// The disabled pairs (docs/robot_setup.md, "Disabled collision pairs"). The planner moves the arms
// (Center of Arms to each tip), the robot-pose chain (root to the Center of Arms) and the fingers;
// the samples draw those, the rest stays at zero.
CollisionSetupResult CollisionPairs(const RobotModel& model, const LinkGeometry& geometry, const Srdf& srdf,
                                    const RobotInitOptions& opt, const DraftArms& arms, const HandGuess hands[2],
                                    std::vector<std::string>* skipped, std::vector<std::string>* warnings) {
  CollisionSetupRobot setup;
  setup.q_default = model.ZeroQ();
  std::set<int> sampled;
  for (int q : PathQ(model, 0, arms.center)) sampled.insert(q);
  for (int s = 0; s < 2; ++s) {
    for (int q : PathQ(model, arms.center, arms.side[s].tip_link)) sampled.insert(q);
  }
  for (int s = 0; s < 2; ++s) {
    const HandGuess& h = hands[s];
    for (const auto& [j, v] : h.held) setup.q_default[model.joint(j).q_index] = v;
    for (const FingerGuess& f : h.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) {
        const int q = model.joint(f.joints[i]).q_index;
        setup.q_default[q] = f.open[i];
        setup.open_hands.emplace_back(q, f.open[i]);
        sampled.insert(q);
      }
    }
  }
  setup.sampled_q.assign(sampled.begin(), sampled.end());
  for (const SrdfDisabledPair& p : srdf.disabled_pairs) {
    const int a = model.FindLink(p.link1), b = model.FindLink(p.link2);
    if (a < 0 || b < 0) {
      const std::string msg = "read srdf '" + opt.srdf_path + "': <disable_collisions> names link '" +
                              (a < 0 ? p.link1 : p.link2) + "' which is not in the URDF";
      if (!opt.lenient) Fail(msg, " (--lenient skips it)");
      skipped->push_back(msg + ": skipped");
      warnings->push_back("--lenient: " + skipped->back());
      continue;
    }
    setup.kept.emplace_back(a, b);
  }
  setup.arm_of_link.assign(model.num_links(), -1);
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < model.num_links(); ++k) {
      for (int a = k; a >= 0; a = model.link(a).parent_link) {
        if (a == arms.side[s].root_link) setup.arm_of_link[k] = s;
      }
    }
  }
  CollisionSetupResult r = ComputeDisabledPairs(model, geometry, setup, opt.collision);
  if (!r.cross_arm_default.empty()) {
    warnings->push_back("the default configuration (zero, hands open) has the arms in collision (" +
                        std::to_string(r.cross_arm_default.size()) + " pairs across the arms); these pairs stay checked");
  }
  return r;
}

ojson HandJson(const RobotModel& model, const HandGuess& h) {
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
  if (!h.held.empty()) {
    ojson held = ojson::object();
    for (const auto& [jn, v] : h.held) held[model.joint(jn).name] = v;
    hand["held_joints"] = held;
  }
  ojson links = ojson::array();
  for (int k : h.links) links.push_back(model.link(k).name);
  hand["links"] = links;
  hand["max_grasp_radius"] = std::max(1.0 / kRadiusRound, std::floor(h.max_grasp_radius * kRadiusRound) / kRadiusRound);
  return hand;
}

// The profile (schemas/robot_profile.schema.json); with --srdf-out the new pairs go to *srdf_pairs.
ojson ProfileJson(const RobotModel& model, const RobotInitOptions& opt, const fs::path& out_dir,
                  const DraftArms& arms, const HandGuess hands[2], const CollisionSetupResult& collision,
                  const std::vector<std::string>& skipped, std::vector<SrdfDisabledPair>* srdf_pairs) {
  ojson j;
  j["name"] = model.name() + (arms.sides.certain ? "" : " (CHECK left/right)");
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
  if (opt.lenient) {
    j["lenient"] = true;
    j["lenient_skipped"] = skipped;
  }
  j["base_link"] = model.link(0).name;
  j["center_of_arms_link"] = model.link(arms.center).name;
  for (int s = 0; s < 2; ++s) {
    j["arms"][s == 0 ? "left" : "right"] = {{"root_link", model.link(arms.side[s].root_link).name},
                                            {"tip_link", model.link(arms.side[s].tip_link).name}};
  }
  for (int s = 0; s < 2; ++s) j["hands"][s == 0 ? "left" : "right"] = HandJson(model, hands[s]);
  // Pairs: parent/child pairs are covered by ignore_adjacent, the input SRDF's pairs by "srdf".
  ojson ignore = ojson::array();
  for (const DisabledLinkPair& p : collision.pairs) {
    if (p.reason == DisableReason::kKept) continue;
    const std::string a = model.link(p.link_a).name, b = model.link(p.link_b).name;
    if (!opt.srdf_out.empty()) {
      srdf_pairs->push_back({a, b, DisableReasonName(p.reason)});
    } else if (!model.AreAdjacent(p.link_a, p.link_b)) {
      ignore.push_back({a, b});
    }
  }
  j["collision"] = {{"ignore_adjacent", true}, {"ignore_pairs", ignore}};
  return j;
}

}  // namespace

RobotInitResult DraftRobotProfile(const RobotInitOptions& opt_in) {
  const std::string what = "robot init '" + opt_in.urdf_path + "'";
  RobotInitOptions opt = opt_in;
  // A relative --package-path is taken from the current directory, as a shell user expects.
  for (std::string& p : opt.package_paths) p = fs::absolute(p).lexically_normal().string();
  CheckOptions(opt, what);
  const fs::path out_dir = fs::absolute(opt.profile_path).parent_path();

  RobotInitResult result;
  std::vector<std::string> uncertain;  // guesses that need --accept-guesses
  std::vector<std::string> skipped;    // upstream defects skipped (--lenient)
  RobotModel::LoadOptions load;
  load.lenient = opt.lenient;
  load.skipped = &skipped;
  const RobotModel model = RobotModel::LoadUrdf(opt.urdf_path, opt.package_paths, load);
  Srdf srdf;
  if (!opt.srdf_path.empty()) srdf = ReadSrdf(opt.srdf_path);
  const LinkGeometry geometry(model);
  result.report.push_back("robot '" + model.name() + "': " + std::to_string(model.num_links()) + " links, " +
                          std::to_string(model.num_q()) + " actuated joints; base_link = URDF root '" +
                          model.link(0).name + "'");

  const DraftArms arms = ChooseArms(model, geometry, srdf, opt, what, &result.report, &uncertain, &skipped);
  HandGuess hands[2];
  AnalyseHands(model, geometry, arms, what, &result.report, &uncertain, hands);
  if (!uncertain.empty() && !opt.accept_guesses) {
    Fail(what, ": ", uncertain.size(), " uncertain guess(es): ", Join(uncertain, "; "),
         "; pass --accept-guesses to write the draft with them marked 'CHECK'");
  }
  for (const std::string& u : uncertain) result.warnings.push_back("accepted guess, marked CHECK: " + u);
  for (const std::string& u : skipped) result.warnings.push_back("--lenient: " + u);
  result.collision = CollisionPairs(model, geometry, srdf, opt, arms, hands, &skipped, &result.warnings);
  for (const Link& l : model.links()) result.link_names.push_back(l.name);

  std::vector<SrdfDisabledPair> srdf_pairs;
  const ojson j = ProfileJson(model, opt, out_dir, arms, hands, result.collision, skipped, &srdf_pairs);
  if (!opt.srdf_out.empty()) WriteSrdf(opt.srdf_out, model.name(), srdf_pairs, opt.srdf_path);
  result.profile_json = j.dump(2) + "\n";
  std::ofstream out(opt.profile_path, std::ios::binary);
  out << result.profile_json;
  if (!out) Fail(what, ": cannot write profile '", opt.profile_path, "'");
  return result;
}

}  // namespace bigrasp
