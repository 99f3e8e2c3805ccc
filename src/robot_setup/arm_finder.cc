#include "robot_setup/arm_finder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>

namespace bigrasp {

namespace {

// carries[k]: the subtree below link k holds a moving joint.
std::vector<bool> CarriesMotion(const RobotModel& model) {
  std::vector<bool> carries(model.num_links(), false);
  for (int k = model.num_links() - 1; k >= 0; --k) {  // children after parents in tree order
    for (int j : model.link(k).child_joints) {
      const Joint& joint = model.joint(j);
      if (joint.moves() || carries[joint.child_link]) carries[k] = true;
    }
  }
  return carries;
}

std::vector<int> MotionChildren(const RobotModel& model, const std::vector<bool>& carries, int link) {
  std::vector<int> out;
  for (int j : model.link(link).child_joints) {
    const Joint& joint = model.joint(j);
    if (joint.moves() || carries[joint.child_link]) out.push_back(j);
  }
  return out;
}

bool IsAncestorOrSelf(const RobotModel& model, int ancestor, int link) {
  for (int k = link; k >= 0; k = model.link(k).parent_link) {
    if (k == ancestor) return true;
  }
  return false;
}

std::vector<std::string> Tokens(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalpha(c)) {
      flush();
      continue;
    }
    if (std::isupper(c) && i > 0 && std::islower(static_cast<unsigned char>(name[i - 1]))) flush();
    cur += static_cast<char>(std::tolower(c));
  }
  flush();
  return out;
}

std::string FormatVec(const Vec3& v) {
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

}  // namespace

int NameSideCue(const std::string& name) {
  bool left = false, right = false;
  for (const std::string& t : Tokens(name)) {
    left = left || t == "l" || t == "left" || t == "lft";
    right = right || t == "r" || t == "right" || t == "rgt";
  }
  return left == right ? 0 : (left ? 1 : -1);
}

std::string ArmCandidate::Describe(const RobotModel& model) const {
  std::ostringstream os;
  os << model.link(root_link).name << " -> " << model.link(tip_link).name << " (" << joints.size()
     << " DoF, leaves '" << model.link(branch_link).name << "')";
  return os.str();
}

ArmSearch FindArmCandidates(const RobotModel& model, int min_dof, int max_dof, const LinkGeometry* geometry) {
  const std::vector<bool> carries = CarriesMotion(model);
  ArmSearch search;
  // Walks the serial chain that leaves link b through child joint j0. Returns false (with the
  // reason in *why) if it is not an arm of min..max DoF ending at a branching hand.
  auto walk = [&](int b, int j0, ArmCandidate* c, std::string* why) {
    c->branch_link = b;
    int cur = model.joint(j0).child_link;
    c->root_link = cur;
    auto pass = [&](int j) {
      const Joint& joint = model.joint(j);
      if (joint.moves()) c->last_joint_link = joint.child_link;
      if (joint.actuated()) c->joints.push_back(j);
    };
    pass(j0);
    bool leaf = false;
    while (true) {
      const std::vector<int> next = MotionChildren(model, carries, cur);
      if (next.empty()) {
        leaf = true;
        break;
      }
      if (next.size() >= 2) {
        c->hand_link = cur;
        break;
      }
      pass(next[0]);
      cur = model.joint(next[0]).child_link;
    }
    const int dof = static_cast<int>(c->joints.size());
    std::ostringstream os;
    os << "'" << model.link(b).name << "' -> '" << model.link(cur).name << "': " << dof << " DoF";
    if (dof < min_dof || dof > max_dof) os << " (an arm needs " << min_dof << "-" << max_dof << ")";
    *why = os.str();
    if (dof < min_dof || dof > max_dof) return false;
    if (leaf) {
      // No moving joint below: a palm-only hand. Tip: down the fixed links from the last moving
      // joint's child to the first link with several child joints, or to the leaf.
      c->palm_only = true;
      c->hand_link = cur;
      int k = c->last_joint_link < 0 ? cur : c->last_joint_link;
      while (model.link(k).child_joints.size() == 1) k = model.joint(model.link(k).child_joints[0]).child_link;
      c->tip_link = k;
      return true;
    }
    // Tip: first link with several child joints on the fixed segment to the hand link.
    c->tip_link = c->hand_link;
    for (int k = c->last_joint_link; k != c->hand_link;) {
      if (model.link(k).child_joints.size() > 1) {
        c->tip_link = k;
        break;
      }
      k = model.joint(MotionChildren(model, carries, k)[0]).child_link;
    }
    return true;
  };

  std::vector<ArmCandidate> found;
  // Rejected chains with their branch link; the hands of chains with arm DoF (accepted or not).
  std::vector<std::pair<int, std::string>> rejected;
  std::vector<int> hands;
  for (int b = 0; b < model.num_links(); ++b) {
    const std::vector<int> starts = MotionChildren(model, carries, b);
    if (starts.size() < 2) continue;
    for (int j0 : starts) {
      ArmCandidate c;
      std::string why;
      const bool ok = walk(b, j0, &c, &why);
      if (c.hand_link >= 0 && static_cast<int>(c.joints.size()) >= min_dof) hands.push_back(c.hand_link);
      if (ok) {
        found.push_back(std::move(c));
      } else if (!c.joints.empty()) {  // chains of mimic joints only are never arms
        rejected.emplace_back(b, why);
      }
    }
  }
  // A chain whose hand holds other candidates is a torso, not an arm.
  for (const ArmCandidate& c : found) {
    bool holds = false;
    for (const ArmCandidate& o : found) {
      if (&o != &c && IsAncestorOrSelf(model, c.hand_link, o.branch_link)) holds = true;
    }
    if (holds) {
      search.rejected.push_back("'" + model.link(c.branch_link).name + "' -> '" + model.link(c.hand_link).name +
                                "': carries other arm candidates (a torso, not an arm)");
    } else {
      search.arms.push_back(c);
    }
  }
  if (geometry) {
    for (ArmCandidate& c : search.arms) {
      c.foot = FootCue(model, *geometry, model.LinkPath(c.root_link, c.hand_link), c.hand_link, c.palm_only);
    }
  }
  // A single arm does not branch off anything: say so for the error message.
  const std::vector<int> from_root = MotionChildren(model, carries, model.root_link());
  if (from_root.size() == 1) {
    ArmCandidate c;
    std::string why;
    if (walk(model.root_link(), from_root[0], &c, &why)) {
      search.rejected.push_back(why + ", an arm, but no other arm leaves a common link with it");
      hands.push_back(c.hand_link);
    }
  }
  // Finger chains (leaving a link inside the hand of an arm-like chain) are not worth listing.
  for (const auto& [b, why] : rejected) {
    bool in_hand = false;
    for (int h : hands) in_hand = in_hand || IsAncestorOrSelf(model, h, b);
    if (!in_hand) search.rejected.push_back(why);
  }
  return search;
}

std::string FootCue(const RobotModel& model, const LinkGeometry& geometry, const std::vector<int>& chain_links,
                    int end_link, bool no_moving_below, const std::vector<std::string>& extra_names) {
  static const char* const kFootWords[] = {"sole", "foot", "feet", "ankle", "toe", "toes", "heel", "leg", "legs", "knee"};
  auto foot_word = [&](const std::string& name) -> std::string {
    for (const std::string& t : Tokens(name)) {
      for (const char* w : kFootWords) {
        if (t == w) return t;
      }
    }
    return "";
  };
  std::vector<int> below;  // end_link and its subtree (tree order: descendants follow their parent)
  for (int k = end_link; k < model.num_links(); ++k) {
    if (k == end_link || (model.link(k).parent_link >= 0 &&
                          std::find(below.begin(), below.end(), model.link(k).parent_link) != below.end())) {
      below.push_back(k);
    }
  }
  for (const std::string& n : extra_names) {
    if (!foot_word(n).empty()) return "its name '" + n + "' says '" + foot_word(n) + "'";
  }
  std::vector<int> named = chain_links;
  named.insert(named.end(), below.begin(), below.end());
  for (int k : named) {
    const std::string w = foot_word(model.link(k).name);
    if (!w.empty()) return "link '" + model.link(k).name + "' says '" + w + "'";
  }
  if (!no_moving_below) return "";
  // Ground plane: the lowest point of the robot's geometry at zero (bounds corners in B).
  const std::vector<Pose> X_BK = model.ForwardKinematics(model.ZeroQ());
  auto lowest = [&](int k) {
    double z = std::numeric_limits<double>::infinity();
    if (!geometry.has_geometry(k)) return z;
    const Eigen::AlignedBox3d& b = geometry.bounds_K(k);
    for (int c = 0; c < 8; ++c) {
      z = std::min(z, (X_BK[k] * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))).z());
    }
    return z;
  };
  double ground = std::numeric_limits<double>::infinity(), end_z = ground;
  for (int k = 0; k < model.num_links(); ++k) ground = std::min(ground, lowest(k));
  for (int k : below) end_z = std::min(end_z, lowest(k));
  if (std::isfinite(end_z) && end_z <= ground + kGroundTouch) {
    std::ostringstream os;
    os.precision(3);
    os << std::fixed << "no moving joint below it and its geometry touches the ground plane of the zero pose (z "
       << end_z << " m in '" << model.link(0).name << "', the robot's lowest point)";
    return os.str();
  }
  return "";
}

SideDecision DecideSides(const RobotModel& model, const ArmCandidate& a, const ArmCandidate& b) {
  SideDecision d;
  // Names: votes over the chain's link names (root .. hand) and joint names.
  auto name_cue = [&](const ArmCandidate& c, std::string* example) {
    int left = 0, right = 0;
    auto vote = [&](const std::string& n) {
      const int s = NameSideCue(n);
      if (s != 0 && example->empty()) *example = n;
      left += s > 0;
      right += s < 0;
    };
    for (int k : model.LinkPath(c.root_link, c.hand_link)) vote(model.link(k).name);
    for (int j : c.joints) vote(model.joint(j).name);
    if (left > 2 * right) return 1;
    if (right > 2 * left) return -1;
    return 0;
  };
  std::string ex_a, ex_b;
  const int na = name_cue(a, &ex_a), nb = name_cue(b, &ex_b);
  const bool names_ok = na != 0 && na == -nb;
  if (names_ok) {
    d.names_cue = "names say '" + ex_a + "' is " + (na > 0 ? "left" : "right") + " and '" + ex_b + "' is " +
                  (nb > 0 ? "left" : "right");
  } else {
    d.names_cue = "names inconclusive (no opposite l/left vs r/right tokens in the two chains)";
  }
  // Geometry: mean position of the chain's links at zero, in B.
  const std::vector<Pose> X_BK = model.ForwardKinematics(model.ZeroQ());
  auto mean_pos = [&](const ArmCandidate& c) {
    Vec3 sum = Vec3::Zero();
    const std::vector<int> path = model.LinkPath(c.root_link, c.hand_link);
    for (int k : path) sum += X_BK[k].translation();
    return Vec3(sum / static_cast<double>(path.size()));
  };
  const Vec3 pa = mean_pos(a), pb = mean_pos(b);
  const Vec3 delta = pa - pb;
  const bool geom_ok = delta.norm() > 1e-3 && std::abs(delta.y()) >= 0.5 * delta.norm();
  const int ga = delta.y() > 0 ? 1 : -1;  // +1: a is left
  if (geom_ok) {
    d.geometry_cue = "geometry: arm '" + model.link(a.root_link).name + "' at mean " + FormatVec(pa) +
                     ", arm '" + model.link(b.root_link).name + "' at " + FormatVec(pb) + " in '" +
                     model.link(0).name + "' at zero: larger y is left (ROS convention)";
  } else {
    d.geometry_cue = "geometry inconclusive: the arms' mean link positions " + FormatVec(pa) + " and " +
                     FormatVec(pb) + " in '" + model.link(0).name + "' are not separated mainly along y";
  }
  int a_left = 0;
  if (names_ok && geom_ok) {
    a_left = na;
    d.certain = na == ga;
    d.decision = d.certain ? "names and geometry agree"
                           : "names and geometry DISAGREE; the names were used (the base frame may not be "
                             "x forward, y left)";
  } else if (names_ok) {
    a_left = na;
    d.decision = "decided by the names (geometry inconclusive)";
  } else if (geom_ok) {
    a_left = ga;
    d.decision = "decided by the geometry (names inconclusive)";
  } else {
    a_left = delta.y() != 0.0 ? ga : 1;
    d.certain = false;
    d.decision = "neither names nor geometry decide; GUESSED by the sign of y";
  }
  d.left = a_left > 0 ? 0 : 1;
  d.right = 1 - d.left;
  return d;
}

}  // namespace bigrasp
