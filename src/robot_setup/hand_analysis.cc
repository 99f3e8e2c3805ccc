#include "robot_setup/hand_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bigrasp {

namespace {

// A joint is uncertain if the mean fingertip-to-reference distance differs between its two limits
// by less than this share of the fingertip's displacement between them (the motion is then mostly
// around the references, e.g. a spread joint, rather than toward or away from them).
constexpr double kMinApproachShare = 0.2;
// A fingertip that moves less than this between the limits does not tell the direction (m).
constexpr double kMinTipMotion = 1e-4;
// Another branch's fingertip moving more than this when a joint moves follows that joint (m).
constexpr double kFollowMotion = 1e-6;
// Samples of the ball centre along the grasp z axis for the aperture.
constexpr int kApertureSteps = 40;

std::string Mm(double metres) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << metres * 1000.0 << " mm";
  return os.str();
}

std::string Vec(const Vec3& v) {
  std::ostringstream os;
  os.precision(4);
  os << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

struct HandContext {
  const RobotModel& model;
  const LinkGeometry& geometry;
  int tip;
  std::vector<int> tips;  // fingertip links
  Vec3 p_TP = Vec3::Zero();

  // Fingertip points in T at robot configuration q.
  std::vector<Vec3> Tips(const VecX& q) const {
    const std::vector<Pose> X_BK = model.ForwardKinematics(q);
    const Pose X_TB = X_BK[tip].inverse();
    std::vector<Vec3> out;
    for (int k : tips) out.push_back(X_TB * (X_BK[k] * geometry.center_K(k)));
    return out;
  }
};

}  // namespace

HandGuess AnalyseHand(const RobotModel& model, const LinkGeometry& geometry, int tip_link, const VecX& q_rest) {
  HandGuess hand;
  hand.tip_link = tip_link;
  const int n = model.num_links();
  const std::string tip_name = model.link(tip_link).name;

  // Hand subtree, palm region, finger branches.
  std::vector<bool> in_hand(n, false), palm(n, false);
  std::vector<int> branch_of(n, -1);
  std::vector<int> roots;  // joint index of each branch's first moving joint
  for (int k = 0; k < n; ++k) {
    const Link& l = model.link(k);
    if (k == tip_link) {
      in_hand[k] = palm[k] = true;
      continue;
    }
    if (l.parent_link < 0 || !in_hand[l.parent_link]) continue;
    in_hand[k] = true;
    const Joint& pj = model.joint(l.parent_joint);
    if (palm[l.parent_link] && !pj.moves()) {
      palm[k] = true;
    } else if (palm[l.parent_link]) {
      branch_of[k] = static_cast<int>(roots.size());
      roots.push_back(l.parent_joint);
    } else {
      branch_of[k] = branch_of[l.parent_link];
    }
  }
  // Geometry below each link (itself included).
  std::vector<bool> geom_below(n, false), geom_strictly_below(n, false);
  for (int k = n - 1; k >= 0; --k) {
    if (geometry.has_geometry(k)) geom_below[k] = true;
    const int p = model.link(k).parent_link;
    if (p >= 0 && geom_below[k]) geom_below[p] = geom_strictly_below[p] = true;
  }
  for (int k = 0; k < n; ++k) {
    if (k == tip_link || (in_hand[k] && geom_below[k])) hand.links.push_back(k);
  }

  HandContext ctx{model, geometry, tip_link, {}, Vec3::Zero()};
  // Palm point: centre of the palm links' geometry in T.
  {
    const std::vector<Pose> X_BK = model.ForwardKinematics(q_rest);
    const Pose X_TB = X_BK[tip_link].inverse();
    Eigen::AlignedBox3d box;
    for (int k = 0; k < n; ++k) {
      if (!palm[k] || !geometry.has_geometry(k)) continue;
      const Eigen::AlignedBox3d& b = geometry.bounds_K(k);
      for (int c = 0; c < 8; ++c) box.extend(X_TB * X_BK[k] * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
    }
    ctx.p_TP = box.isEmpty() ? Vec3::Zero() : Vec3(box.center());
    hand.p_TP = ctx.p_TP;
    hand.notes.push_back("palm: '" + tip_name + "' and its fixed children; palm point (centre of their geometry) " +
                         Vec(ctx.p_TP) + " in '" + tip_name + "'" +
                         (box.isEmpty() ? " (no palm geometry: the link origin)" : ""));
  }

  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& joint = model.joint(j);
    if (joint.moves() && joint.is_mimic && in_hand[joint.child_link]) hand.mimic_joints.push_back(j);
  }
  if (roots.empty()) {
    hand.problems.push_back("hand at '" + tip_name + "' has no movable joint (no finger to close)");
    return hand;
  }
  std::vector<int> finger_branch, tip_branch;
  for (size_t b = 0; b < roots.size(); ++b) {
    FingerGuess f;
    for (int j = 0; j < model.num_joints(); ++j) {
      const Joint& joint = model.joint(j);
      if (joint.actuated() && branch_of[joint.child_link] == static_cast<int>(b)) f.joints.push_back(j);
    }
    for (int k = 0; k < n; ++k) {
      if (branch_of[k] == static_cast<int>(b) && geometry.has_geometry(k) && !geom_strictly_below[k]) {
        ctx.tips.push_back(k);
        tip_branch.push_back(static_cast<int>(b));
      }
    }
    if (f.joints.empty()) continue;  // mimic-only branch: follows its master
    f.name = model.joint(f.joints.front()).name;
    finger_branch.push_back(static_cast<int>(b));
    hand.fingers.push_back(std::move(f));
  }
  hand.fingertip_links = ctx.tips;
  if (hand.fingers.empty()) {
    hand.problems.push_back("hand at '" + tip_name + "': its moving joints are all mimics of joints outside the hand");
    return hand;
  }
  if (ctx.tips.empty()) {
    hand.problems.push_back("hand at '" + tip_name + "': no finger link has collision geometry (no fingertip to measure)");
    return hand;
  }

  // Open / closed, per actuated joint: the limit at which the finger's own fingertips are nearer
  // (mean distance) to the references: the palm point and the fingertips of other branches that
  // this joint moves too (mimic followers, e.g. the opposite jaw). Two passes: the other finger
  // joints at q_rest, then at the first pass's open values.
  VecX q_base = q_rest;
  for (int pass = 0; pass < 2; ++pass) {
    const bool last = pass == 1;
    for (size_t fi = 0; fi < hand.fingers.size(); ++fi) {
      FingerGuess& f = hand.fingers[fi];
      f.open.assign(f.joints.size(), 0.0);
      f.closed.assign(f.joints.size(), 0.0);
      for (size_t i = 0; i < f.joints.size(); ++i) {
        const Joint& joint = model.joint(f.joints[i]);
        const double lo = model.q_lower()[joint.q_index], hi = model.q_upper()[joint.q_index];
        VecX q_lo = q_base, q_hi = q_base;
        q_lo[joint.q_index] = lo;
        q_hi[joint.q_index] = hi;
        const std::vector<Vec3> t_lo = ctx.Tips(q_lo), t_hi = ctx.Tips(q_hi);
        std::vector<Vec3> ref_lo{ctx.p_TP}, ref_hi{ctx.p_TP};
        std::vector<size_t> own;
        for (size_t t = 0; t < ctx.tips.size(); ++t) {
          if (tip_branch[t] == finger_branch[fi]) {
            own.push_back(t);
          } else if ((t_lo[t] - t_hi[t]).norm() > kFollowMotion) {
            ref_lo.push_back(t_lo[t]);
            ref_hi.push_back(t_hi[t]);
          }
        }
        double d_lo = 0, d_hi = 0, motion = 0;
        for (size_t t : own) {
          for (size_t r = 0; r < ref_lo.size(); ++r) {
            d_lo += (t_lo[t] - ref_lo[r]).norm();
            d_hi += (t_hi[t] - ref_hi[r]).norm();
          }
          motion = std::max(motion, (t_lo[t] - t_hi[t]).norm());
        }
        const double m = own.empty() ? 1.0 : double(own.size() * ref_lo.size());
        d_lo /= m;
        d_hi /= m;
        const bool lo_closed = d_lo < d_hi;
        f.open[i] = lo_closed ? hi : lo;
        f.closed[i] = lo_closed ? lo : hi;
        if (!last) continue;
        std::ostringstream os;
        os << "finger '" << f.name << "' joint '" << joint.name << "': fingertip" << (own.size() == 1 ? "" : "s")
           << " " << Mm(std::min(d_lo, d_hi)) << " from the palm point" << (ref_lo.size() > 1 ? " and following tips" : "")
           << " at " << (lo_closed ? "lower" : "upper") << " limit " << (lo_closed ? lo : hi) << " (closed), "
           << Mm(std::max(d_lo, d_hi)) << " at " << (lo_closed ? "upper" : "lower") << " limit " << (lo_closed ? hi : lo)
           << " (open)";
        const bool certain = !own.empty() && motion > kMinTipMotion && std::abs(d_lo - d_hi) >= kMinApproachShare * motion;
        if (certain) {
          hand.notes.push_back(os.str());
        } else {
          f.certain = false;
          os << "; cannot tell open from closed: " << (own.empty() ? "the finger has no fingertip geometry" :
                                                         "the distance changes by " + Mm(std::abs(d_lo - d_hi)) +
                                                         " while the fingertip moves " + Mm(motion));
          hand.problems.push_back(os.str());
        }
      }
    }
    for (const FingerGuess& f : hand.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) q_base[model.joint(f.joints[i]).q_index] = f.open[i];
    }
  }
  // Robot configuration at closure t (0 open, 1 closed) of every finger.
  auto closure_q = [&](double t) {
    VecX q = q_rest;
    for (const FingerGuess& f : hand.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) {
        q[model.joint(f.joints[i]).q_index] = f.open[i] + t * (f.closed[i] - f.open[i]);
      }
    }
    return q;
  };

  // Grasp point: centroid of the fingertip points at mid closure (every finger half-way from open
  // to closed); a single fingertip closes against the palm, so the palm point joins it.
  std::vector<Vec3> mid = ctx.Tips(closure_q(0.5));
  if (mid.size() == 1) mid.push_back(ctx.p_TP);
  Vec3 g = Vec3::Zero();
  for (const Vec3& p : mid) g += p;
  g /= static_cast<double>(mid.size());
  double rms = 0;
  for (const Vec3& p : mid) rms += (p - g).squaredNorm();
  rms = std::sqrt(rms / static_cast<double>(mid.size()));
  hand.notes.push_back("grasp point " + Vec(g) + " in '" + tip_name + "': centroid of the " +
                       std::to_string(mid.size()) + (ctx.tips.size() == 1 ? " fingertip and palm" : " fingertip") +
                       " points at mid closure (rms spread " + Mm(rms) + ")");

  // z: palm point -> grasp point.
  Vec3 z = g - ctx.p_TP;
  if (z.norm() < 1e-3) {
    hand.problems.push_back("hand at '" + tip_name + "': the grasp point " + Vec(g) +
                            " is within 1 mm of the palm point; no approach direction");
    z = Vec3::UnitZ();
  }
  z.normalize();

  // y: the actuated finger joints' axes at the open hand, oriented so that closing is a negative
  // rotation about y (the convention of the ARMAR-III GCP and the PR2 test profile), or z x the
  // closing motion of a prismatic jaw; summed and made orthogonal to z.
  const VecX q_open = closure_q(0.0);
  const std::vector<Pose> X_BK_open = model.ForwardKinematics(q_open);
  const Pose X_TB = X_BK_open[tip_link].inverse();
  Vec3 y_sum = Vec3::Zero();
  for (const FingerGuess& f : hand.fingers) {
    for (size_t i = 0; i < f.joints.size(); ++i) {
      const Joint& joint = model.joint(f.joints[i]);
      const Vec3 a_T = (X_TB * X_BK_open[joint.parent_link]).linear() * joint.X_PJ.linear() * joint.axis_J;
      const double sense = f.closed[i] > f.open[i] ? 1.0 : -1.0;
      if (joint.type == JointType::kPrismatic) {
        y_sum += z.cross(sense * a_T);  // x = the jaw's closing motion
      } else {
        y_sum -= sense * a_T;  // fingers close by a negative rotation about y
      }
    }
  }
  Vec3 y = y_sum - y_sum.dot(z) * z;
  if (y.norm() < 1e-6 * std::max(1.0, y_sum.norm()) || y.norm() < 1e-9) {
    hand.problems.push_back("hand at '" + tip_name + "': the finger joint axes give no wrap axis orthogonal to z");
    y = z.unitOrthogonal();
  }
  y.normalize();
  const Vec3 x = y.cross(z);
  Mat3 R_TG;
  R_TG.col(0) = x;
  R_TG.col(1) = y;
  R_TG.col(2) = z;
  hand.X_TG = Pose::Identity();
  hand.X_TG.linear() = R_TG;
  hand.X_TG.translation() = g;
  hand.notes.push_back("grasp frame: z " + Vec(z) + " from the palm point toward the grasp point; y " + Vec(y) +
                       " = mean finger joint axis, closing = negative rotation about y (prismatic: z x closing motion), made "
                       "orthogonal to z");

  // Aperture: largest ball centred on the grasp z axis, between the grasp point and the outer end
  // of the open fingertips (their geometry's farthest extent along z), that touches no hand link
  // of the open hand.
  const Pose X_BT = X_BK_open[tip_link];
  double depth = 0;
  for (int k : ctx.tips) {
    const Eigen::AlignedBox3d& b = geometry.bounds_K(k);
    const Pose X_TK = X_TB * X_BK_open[k];
    for (int c = 0; c < 8; ++c) {
      depth = std::max(depth, (X_TK * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)) - g).dot(z));
    }
  }
  double best_r = 0, best_d = 0;
  for (int s = 0; s <= kApertureSteps; ++s) {
    const double d = depth * s / kApertureSteps;
    const Vec3 c_B = X_BT * (g + d * z);
    double r = std::numeric_limits<double>::infinity();
    for (int k : hand.links) {
      if (geometry.has_geometry(k)) r = std::min(r, geometry.DistanceToPoint(k, X_BK_open[k], c_B));
    }
    if (r > best_r) {
      best_r = r;
      best_d = d;
    }
    if (depth == 0) break;
  }
  hand.aperture_radius = best_r;
  hand.max_grasp_radius = best_r * (1.0 - kGraspRadiusMargin);
  {
    std::ostringstream os;
    os << "max grasp radius " << Mm(hand.max_grasp_radius) << ": the largest ball the open hand holds has radius "
       << Mm(best_r) << " (centre on the grasp z axis " << Mm(best_d) << " beyond the grasp point, searched up to the "
       << "open fingertips' outer end at " << Mm(depth) << "), minus a " << 100 * kGraspRadiusMargin << "% margin";
    hand.notes.push_back(os.str());
  }
  return hand;
}

}  // namespace bigrasp
