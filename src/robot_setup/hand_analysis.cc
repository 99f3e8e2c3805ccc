#include "robot_setup/hand_analysis.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "core/strings.h"

namespace bigrasp {

namespace {

// A joint is uncertain if the mean fingertip-to-reference distance differs between its two limits
// by less than this share of the fingertip's displacement between them (the motion is then mostly
// around the references, e.g. a spread joint, rather than toward or away from them).
constexpr double kMinApproachShare = 0.2;
// The aperture rule keeps a pair of links whose distance changes by at least this share of the
// moving link's displacement (surfaces the link moves toward or away from, not beside).
constexpr double kAperturePairShare = 0.25;
// A fingertip that moves less than this between the limits does not tell the direction (m).
constexpr double kMinTipMotion = 1e-4;
// Another branch's fingertip moving more than this when a joint moves follows that joint (m).
constexpr double kFollowMotion = 1e-6;
// Samples of the ball centre along the grasp z axis for the aperture.
constexpr int kApertureSteps = 40;
// The grasp point moves off the fingertips' centroid only to a point holding a ball this much
// larger (the centroid of a symmetric hand stays).
constexpr double kCentringGain = 1.25;


std::string Vec(const Vec3& v) {
  std::ostringstream os;
  os.precision(4);
  os << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The hand's structure below T: which links are in the hand, the palm (T and its fixed
// descendants), the finger branch of every other hand link, and the moving joint starting each.
struct HandTree {
  std::vector<bool> in_hand, palm;
  std::vector<int> branch_of;  // -1: palm or outside the hand
  std::vector<int> roots;      // joint index of each branch's first moving joint
  std::vector<bool> geom_below, geom_strictly_below;
};

HandTree BuildTree(const RobotModel& model, const LinkGeometry& geometry, int tip_link) {
  const int n = model.num_links();
  HandTree t;
  t.in_hand.assign(n, false);
  t.palm.assign(n, false);
  t.branch_of.assign(n, -1);
  for (int k = 0; k < n; ++k) {
    const Link& l = model.link(k);
    if (k == tip_link) {
      t.in_hand[k] = t.palm[k] = true;
      continue;
    }
    if (l.parent_link < 0 || !t.in_hand[l.parent_link]) continue;
    t.in_hand[k] = true;
    const Joint& pj = model.joint(l.parent_joint);
    if (t.palm[l.parent_link] && !pj.moves()) {
      t.palm[k] = true;
    } else if (t.palm[l.parent_link]) {
      t.branch_of[k] = static_cast<int>(t.roots.size());
      t.roots.push_back(l.parent_joint);
    } else {
      t.branch_of[k] = t.branch_of[l.parent_link];
    }
  }
  t.geom_below.assign(n, false);
  t.geom_strictly_below.assign(n, false);
  for (int k = n - 1; k >= 0; --k) {
    if (geometry.has_geometry(k)) t.geom_below[k] = true;
    const int p = model.link(k).parent_link;
    if (p >= 0 && t.geom_below[k]) t.geom_below[p] = t.geom_strictly_below[p] = true;
  }
  return t;
}

struct HandContext {
  const RobotModel& model;
  const LinkGeometry& geometry;
  int tip;
  std::vector<int> tips;  // fingertip links
  Vec3 p_TP = Vec3::Zero();
  std::vector<int> clamped_mimics;  // hand mimic joints kept inside their limits (as the hand model does)

  // Link poses at q with the clamped mimic joints inside their limits.
  std::vector<Pose> Fk(const VecX& q) const {
    JointOverrides ov;
    for (int j : clamped_mimics) {
      const Joint& joint = model.joint(j);
      const double v = model.JointValue(j, q);
      const double c = std::clamp(v, joint.lower, joint.upper);
      if (c != v) ov.push_back({j, c});
    }
    return model.ForwardKinematics(q, ov);
  }
  // Fingertip points in T at robot configuration q.
  std::vector<Vec3> Tips(const VecX& q) const {
    const std::vector<Pose> X_BK = Fk(q);
    const Pose X_TB = X_BK[tip].inverse();
    std::vector<Vec3> out;
    for (int k : tips) out.push_back(X_TB * (X_BK[k] * geometry.center_K(k)));
    return out;
  }
};

// A joint's usable range: its limits, narrowed to the values at which its clamped mimic followers
// move when it moves no geometry itself (a drive joint) or spans more than 2 pi.
struct JointRange {
  double lo = 0, hi = 0;
  std::string note;  // why it differs from the limits, "" if it does not
};

JointRange UsableRange(const HandContext& ctx, const Joint& joint, bool moves_own_geometry) {
  const RobotModel& model = ctx.model;
  JointRange r;
  r.lo = model.q_lower()[joint.q_index];
  r.hi = model.q_upper()[joint.q_index];
  double f_lo = std::numeric_limits<double>::infinity(), f_hi = -f_lo;
  for (int j : ctx.clamped_mimics) {
    const Joint& m = model.joint(j);
    if (m.q_index != joint.q_index || m.multiplier == 0.0) continue;
    double a = (m.lower - m.offset) / m.multiplier, b = (m.upper - m.offset) / m.multiplier;
    if (a > b) std::swap(a, b);
    f_lo = std::min(f_lo, a);
    f_hi = std::max(f_hi, b);
  }
  const bool wide = joint.type != JointType::kPrismatic && r.hi - r.lo > 2 * M_PI + 1e-9;
  const bool has_followers = f_lo <= f_hi;
  if (!moves_own_geometry && has_followers) {
    if (f_lo > r.lo || f_hi < r.hi) {
      r.note = "it moves no geometry itself (a drive joint); its mimic followers move for values in [" + Num(f_lo) +
               ", " + Num(f_hi) + "] only";
    }
    r.lo = std::max(r.lo, f_lo);
    r.hi = std::min(r.hi, f_hi);
  } else if (wide) {
    const double a = has_followers ? f_lo : -M_PI, b = has_followers ? f_hi : M_PI;
    r.note = "its limits [" + Num(r.lo) + ", " + Num(r.hi) + "] span more than 2 pi; used within [" + Num(a) + ", " +
             Num(b) + "]" + (has_followers ? " (where its mimic followers move)" : "");
    r.lo = std::max(r.lo, a);
    r.hi = std::min(r.hi, b);
  }
  return r;
}

// Convex hull of 2D points, counter-clockwise (Andrew's monotone chain); fewer than 3 points or
// collinear ones give their extreme points.
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Inside (or within tol of) a counter-clockwise hull; a hull of 1-2 points is a point / segment.
bool InsideHull2d(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& q, double tol) {
  auto seg_dist = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& x) {
    const Eigen::Vector2d d = b - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * d - x).norm();
  };
  if (h.empty()) return false;
  if (h.size() == 1) return (h[0] - q).norm() <= tol;
  if (h.size() == 2) return seg_dist(h[0], h[1], q) <= tol;
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    const double c = (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
    if (c < 0 && seg_dist(a, b, q) > tol) return false;
  }
  return true;
}

// Principal axes (columns, by increasing spread) and the centre of a point cloud.
void PrincipalAxes(const std::vector<Vec3>& pts, Vec3* centre, Mat3* axes, Vec3* spread) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : pts) c += p;
  c /= static_cast<double>(std::max<size_t>(1, pts.size()));
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : pts) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  *centre = c;
  *axes = es.eigenvectors();
  *spread = es.eigenvalues();
}

// A palm-only hand (no moving joint below T): the palm face it presses with.
void AnalysePalmOnly(const RobotModel& model, const LinkGeometry& geometry, const VecX& q_rest,
                     const Vec3& facing_B, HandGuess* hand) {
  const int tip = hand->tip_link;
  const std::string tip_name = model.link(tip).name;
  hand->palm_only = true;
  const std::vector<Pose> X_BK = model.ForwardKinematics(q_rest);
  const Pose X_TB = X_BK[tip].inverse();
  std::vector<Vec3> cloud;
  for (int k : hand->links) {
    for (const Vec3& p : geometry.BoundsCorners_K(k)) cloud.push_back(X_TB * X_BK[k] * p);
  }
  if (cloud.empty()) {
    hand->problems.push_back("hand at '" + tip_name + "' has no movable joint and no collision geometry (nothing to "
                             "grasp with)");
    return;
  }
  Vec3 c;
  Mat3 axes;
  Vec3 spread;
  PrincipalAxes(cloud, &c, &axes, &spread);
  Vec3 z = axes.col(0), y = axes.col(2);
  const Vec3 facing_T = X_TB * facing_B;
  if (z.dot(facing_T - c) < 0) z = -z;
  // Extents along the axes.
  auto extent = [&](const Vec3& a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& p : cloud) {
      lo = std::min(lo, (p - c).dot(a));
      hi = std::max(hi, (p - c).dot(a));
    }
    return hi - lo;
  };
  const double thick = extent(z), width = extent(axes.col(1)), length = extent(y);
  if (spread[1] < 1.5 * spread[0]) {
    hand->notes.push_back("palm: no clearly thinnest direction (extents " + Mm(thick) + " x " + Mm(width) + " x " +
                          Mm(length) + "): the face toward the other hand at zero was taken");
  }
  // The palm surface along z through the centre: distance from a far point, twice.
  double t = 0.5 * (thick + width + length);
  for (int it = 0; it < 3; ++it) {
    double d = std::numeric_limits<double>::infinity();
    const Vec3 p_B = X_BK[tip] * (c + t * z);
    for (int k : hand->links) {
      if (geometry.has_geometry(k)) d = std::min(d, geometry.DistanceToPoint(k, X_BK[k], p_B));
    }
    if (!std::isfinite(d)) break;
    t -= d;
  }
  const Vec3 origin = c + t * z;
  y = (y - y.dot(z) * z).normalized();
  const Vec3 x = y.cross(z);
  hand->X_TG = Pose::Identity();
  hand->X_TG.linear().col(0) = x;
  hand->X_TG.linear().col(1) = y;
  hand->X_TG.linear().col(2) = z;
  hand->X_TG.translation() = origin;
  hand->p_TP = c;
  hand->max_grasp_radius = kPalmOnlyRadiusShare * width;
  hand->aperture_radius = 0.0;
  hand->notes.push_back("palm-only hand (no movable joint below '" + tip_name + "'): it grasps by pressing its palm "
                        "(palm candidates only)");
  hand->notes.push_back("palm face: the hand geometry's thinnest principal axis " + Vec(z) + " in '" + tip_name +
                        "', signed toward the other hand at zero, is the grasp frame's z (outward normal); origin " +
                        Vec(origin) + " where it leaves the palm surface; y " + Vec(y) + " = the longest axis (" +
                        Mm(length) + "); palm " + Mm(width) + " wide, " + Mm(thick) + " thick");
  hand->notes.push_back("max grasp radius " + Mm(hand->max_grasp_radius) + ": " + Num(kPalmOnlyRadiusShare) +
                        " x the palm face's width (the palms squeeze objects at least twice that thick)");
}

}  // namespace

namespace {

// One hand's analysis as named steps over shared state (AnalyseHand runs them in order; see the
// header for the rules each implements).
struct Analysis {
  const RobotModel& model;
  const LinkGeometry& geometry;
  const int tip_link;
  const VecX q_rest;
  const int n;
  const std::string tip_name;
  const HandTree tree;
  HandContext ctx;
  HandGuess hand;
  std::vector<int> finger_branch, tip_branch;  // the branch of each finger, of each fingertip
  std::vector<bool> finger_has_tips;           // the finger's own branch has fingertip geometry
  std::vector<std::vector<bool>> held;         // per finger joint: held (abduction)
  Vec3 approach = Vec3::Zero();                // palm point -> fingertip centroid at rest
  Vec3 g = Vec3::Zero(), z = Vec3::UnitZ();    // grasp point and approach axis, in T

  Analysis(const RobotModel& m, const LinkGeometry& geo, int tip, const VecX& q)
      : model(m), geometry(geo), tip_link(tip), q_rest(q), n(m.num_links()), tip_name(m.link(tip).name),
        tree(BuildTree(m, geo, tip)), ctx{m, geo, tip, {}, Vec3::Zero(), {}} {
    hand.tip_link = tip;
  }

  // Hand links (the tip and every hand link with geometry below it), the hand's mimic joints and
  // those the analysis FK clamps.
  void HandLinksAndMimics() {
    for (int k = 0; k < n; ++k) {
      if (k == tip_link || (tree.in_hand[k] && tree.geom_below[k])) hand.links.push_back(k);
    }

    for (int j = 0; j < model.num_joints(); ++j) {
      const Joint& joint = model.joint(j);
      if (!joint.moves() || !joint.is_mimic || !tree.in_hand[joint.child_link]) continue;
      hand.mimic_joints.push_back(j);
      // Clamped as the hand model clamps: a follower whose value at rest lies inside its limits.
      const double v = model.JointValue(j, q_rest);
      if (joint.type != JointType::kContinuous && v >= joint.lower - 1e-9 && v <= joint.upper + 1e-9) {
        ctx.clamped_mimics.push_back(j);
      }
    }
  }
  // Palm point: centre of the palm links' geometry in T.
  void PalmPoint() {
    const std::vector<Pose> X_BK = ctx.Fk(q_rest);
    const Pose X_TB = X_BK[tip_link].inverse();
    Eigen::AlignedBox3d box;
    for (int k = 0; k < n; ++k) {
      if (!tree.palm[k] || !geometry.has_geometry(k)) continue;
      const Eigen::AlignedBox3d& b = geometry.bounds_K(k);
      for (int c = 0; c < 8; ++c) box.extend(X_TB * X_BK[k] * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
    }
    ctx.p_TP = box.isEmpty() ? Vec3::Zero() : Vec3(box.center());
    hand.p_TP = ctx.p_TP;
    hand.notes.push_back("palm: '" + tip_name + "' and its fixed children; palm point (centre of their geometry) " +
                         Vec(ctx.p_TP) + " in '" + tip_name + "'" +
                         (box.isEmpty() ? " (no palm geometry: the link origin)" : ""));
  }
  // Fingers (one per branch with actuated joints) and fingertips; false: a structural problem.
  bool CollectFingers() {
    for (size_t b = 0; b < tree.roots.size(); ++b) {
      FingerGuess f;
      for (int j = 0; j < model.num_joints(); ++j) {
        const Joint& joint = model.joint(j);
        if (joint.actuated() && tree.branch_of[joint.child_link] == static_cast<int>(b)) f.joints.push_back(j);
      }
      bool tips = false;
      for (int k = 0; k < n; ++k) {
        if (tree.branch_of[k] == static_cast<int>(b) && geometry.has_geometry(k) && !tree.geom_strictly_below[k]) {
          ctx.tips.push_back(k);
          tip_branch.push_back(static_cast<int>(b));
          tips = true;
        }
      }
      if (f.joints.empty()) continue;  // mimic-only branch: follows its master
      f.name = model.joint(f.joints.front()).name;
      finger_branch.push_back(static_cast<int>(b));
      finger_has_tips.push_back(tips);
      hand.fingers.push_back(std::move(f));
    }
    hand.fingertip_links = ctx.tips;
    if (hand.fingers.empty()) {
      hand.problems.push_back("hand at '" + tip_name + "': its moving joints are all mimics of joints outside the hand");
      return false;
    }
    if (ctx.tips.empty()) {
      hand.problems.push_back("hand at '" + tip_name + "': no finger link has collision geometry (no fingertip to measure)");
      return false;
    }
    return true;
  }
  // Approach direction at rest (for the abduction rule).
  void ApproachAtRest() {
    // Approach direction at rest: palm point -> fingertip centroid (for the abduction rule).
    approach = Vec3::Zero();
    {
      for (const Vec3& p : ctx.Tips(q_rest)) approach += p;
      approach = approach / static_cast<double>(ctx.tips.size()) - ctx.p_TP;
      if (approach.norm() > 1e-3) approach.normalize();
      else approach.setZero();
    }
  }
  // Open / closed of finger joint i of finger fi (pass 0: the other finger joints at q_rest, pass 1:
  // at the first pass's open values; *q_base holds them): abduction, the fingertip rule, the
  // aperture rule.
  void ClassifyJoint(size_t fi, size_t i, int pass, VecX* q_base) {
    const bool last = pass == 1;
    FingerGuess& f = hand.fingers[fi];
    const Joint& joint = model.joint(f.joints[i]);
    if (held[fi][i]) return;
    const bool own_geometry = finger_has_tips[fi];
    const JointRange range = UsableRange(ctx, joint, own_geometry);
    const double lo = range.lo, hi = range.hi;
    std::string prefix = "finger '" + f.name + "' joint '" + joint.name + "': ";
    if (!range.note.empty() && last) hand.notes.push_back(prefix + range.note);
    if (!(lo < hi)) {
      f.open[i] = f.closed[i] = std::clamp(0.0, std::min(lo, hi), std::max(lo, hi));
      if (last) {
        f.certain = false;
        hand.problems.push_back(prefix + "moves nothing within its limits; cannot tell open from closed");
      }
      return;
    }
    // Abduction: turns its own geometry about an axis along the approach.
    if (pass == 0 && own_geometry && joint.type == JointType::kRevolute && approach.norm() > 0) {
      const std::vector<Pose> X_BK = ctx.Fk(*q_base);
      const Vec3 a_T = (X_BK[tip_link].inverse() * X_BK[joint.parent_link]).linear() * joint.X_PJ.linear() *
                       joint.axis_J;
      const double c = std::abs(a_T.normalized().dot(approach));
      if (c >= std::cos(kAbductionAxisDeg * M_PI / 180.0)) {
        const double neutral = std::clamp(0.0, lo, hi);
        held[fi][i] = true;
        f.open[i] = f.closed[i] = neutral;
        (*q_base)[joint.q_index] = neutral;
        std::ostringstream os;
        os << "joint '" << joint.name << "' is an abduction (spread) joint: its axis is "
           << std::lround(std::acos(std::min(1.0, c)) * 180.0 / M_PI)
           << " deg from the approach direction (palm point -> fingertips), so it turns the finger sideways "
              "instead of closing it: held at " << neutral << " (its zero, clamped into its range)";
        hand.notes.push_back(os.str());
        return;
      }
    }
    VecX q_lo = *q_base, q_hi = *q_base;
    q_lo[joint.q_index] = lo;
    q_hi[joint.q_index] = hi;
    const std::vector<Vec3> t_lo = ctx.Tips(q_lo), t_hi = ctx.Tips(q_hi);
    std::vector<size_t> own, follow;
    for (size_t t = 0; t < ctx.tips.size(); ++t) {
      if (tip_branch[t] == finger_branch[fi]) {
        own.push_back(t);
      } else if ((t_lo[t] - t_hi[t]).norm() > kFollowMotion) {
        follow.push_back(t);
      }
    }
    // A drive joint (no geometry of its own) closes its followers' links against the palm.
    const bool drive = own.empty() && !follow.empty();
    if (drive) own.swap(follow);
    std::vector<Vec3> ref_lo, ref_hi;
    const bool jaws = joint.type == JointType::kPrismatic && !follow.empty();
    if (!jaws) {
      ref_lo.push_back(ctx.p_TP);
      ref_hi.push_back(ctx.p_TP);
    }
    for (size_t t : follow) {
      ref_lo.push_back(t_lo[t]);
      ref_hi.push_back(t_hi[t]);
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
    bool lo_closed = d_lo < d_hi;
    bool certain = !own.empty() && motion > kMinTipMotion && std::abs(d_lo - d_hi) >= kMinApproachShare * motion;
    std::ostringstream os;
    os << prefix << (drive ? "the fingertips it drives" : own.size() == 1 ? "fingertip" : "fingertips") << " "
       << Mm(std::min(d_lo, d_hi)) << " from "
       << (jaws ? "the opposite jaw" : ref_lo.size() > 1 ? "the palm point and following tips" : "the palm point")
       << " at " << (lo_closed ? "lower" : "upper") << " end " << (lo_closed ? lo : hi) << " (closed), "
       << Mm(std::max(d_lo, d_hi)) << " at " << (lo_closed ? "upper" : "lower") << " end " << (lo_closed ? hi : lo)
       << " (open)";
    std::string why_not = own.empty() ? "the finger has no fingertip geometry"
                                      : "the distance changes by " + Mm(std::abs(d_lo - d_hi)) +
                                            " while the fingertip moves " + Mm(motion);
    if (!certain) {
      // Aperture rule: the geometry the joint moves against the hand geometry it moves toward
      // or away from.
      const std::vector<Pose> X_lo = ctx.Fk(q_lo), X_hi = ctx.Fk(q_hi);
      const Pose X_TB_lo = X_lo[tip_link].inverse(), X_TB_hi = X_hi[tip_link].inverse();
      double s_lo = 0, s_hi = 0, a_motion = 0;
      int pairs = 0;
      for (int a : hand.links) {
        if (!geometry.has_geometry(a)) continue;
        const Vec3 ca_lo = X_TB_lo * X_lo[a] * geometry.center_K(a), ca_hi = X_TB_hi * X_hi[a] * geometry.center_K(a);
        const double ma = (ca_lo - ca_hi).norm();
        if (ma <= kMinTipMotion) continue;
        a_motion = std::max(a_motion, ma);
        for (int b : hand.links) {
          if (b == a || !geometry.has_geometry(b) || model.AreAdjacent(a, b)) continue;
          const double da = geometry.DistanceBetween(a, X_lo[a], b, X_lo[b]);
          const double db = geometry.DistanceBetween(a, X_hi[a], b, X_hi[b]);
          if (std::abs(da - db) < kAperturePairShare * ma) continue;
          s_lo += da;
          s_hi += db;
          ++pairs;
        }
      }
      if (pairs > 0 && std::abs(s_lo - s_hi) / pairs >= kMinApproachShare * a_motion) {
        certain = true;
        lo_closed = s_lo < s_hi;
        std::ostringstream ap;
        ap << prefix << "aperture between the surfaces it moves and those they face (" << pairs
           << " link pairs): " << Mm(std::min(s_lo, s_hi) / pairs) << " mean at " << (lo_closed ? "lower" : "upper")
           << " end " << (lo_closed ? lo : hi) << " (closed), " << Mm(std::max(s_lo, s_hi) / pairs) << " at "
           << (lo_closed ? "upper" : "lower") << " end " << (lo_closed ? hi : lo)
           << " (open); the fingertip distances did not decide (" << why_not << ")";
        os.str(ap.str());
      } else if (pairs == 0) {
        why_not += "; no surface of the hand comes nearer or goes farther as it moves (aperture rule)";
      } else {
        why_not += "; the aperture between the surfaces it moves and those they face changes by " +
                   Mm(std::abs(s_lo - s_hi) / pairs);
      }
    }
    f.open[i] = lo_closed ? hi : lo;
    f.closed[i] = lo_closed ? lo : hi;
    if (!last) return;
    if (certain) {
      hand.notes.push_back(os.str());
    } else {
      f.certain = false;
      hand.problems.push_back(os.str() + "; cannot tell open from closed: " + why_not);
    }
  }

  // Open / closed of every finger joint, two passes. Held joints stay at their value in both.
  void OpenAndClosed() {
    held.resize(hand.fingers.size());
    VecX q_base = q_rest;
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t fi = 0; fi < hand.fingers.size(); ++fi) {
        FingerGuess& f = hand.fingers[fi];
        f.open.resize(f.joints.size(), 0.0);
        f.closed.resize(f.joints.size(), 0.0);
        held[fi].resize(f.joints.size(), false);
        for (size_t i = 0; i < f.joints.size(); ++i) ClassifyJoint(fi, i, pass, &q_base);
      }
      for (const FingerGuess& f : hand.fingers) {
        for (size_t i = 0; i < f.joints.size(); ++i) q_base[model.joint(f.joints[i]).q_index] = f.open[i];
      }
    }
  }

  // Held joints leave their fingers (a finger of held joints only disappears); false: nothing closes.
  bool DropHeldJoints() {
    std::vector<FingerGuess> kept;
    for (size_t fi = 0; fi < hand.fingers.size(); ++fi) {
      const FingerGuess& f = hand.fingers[fi];
      FingerGuess k;
      k.name = f.name;
      k.certain = f.certain;
      for (size_t i = 0; i < f.joints.size(); ++i) {
        if (held[fi][i]) {
          hand.held.emplace_back(f.joints[i], f.open[i]);
        } else {
          k.joints.push_back(f.joints[i]);
          k.open.push_back(f.open[i]);
          k.closed.push_back(f.closed[i]);
        }
      }
      if (k.joints.empty()) continue;
      k.name = model.joint(k.joints.front()).name;
      kept.push_back(std::move(k));
    }
    hand.fingers = std::move(kept);
    if (hand.fingers.empty()) {
      hand.problems.push_back("hand at '" + tip_name + "': every finger joint is an abduction joint (nothing closes)");
      return false;
    }
    return true;
  }
  // Robot configuration at closure t (0 open, 1 closed) of every finger, held joints at their value.
  VecX ClosureQ(double t) const {
    VecX q = q_rest;
    for (const auto& [j, v] : hand.held) q[model.joint(j).q_index] = v;
    for (const FingerGuess& f : hand.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) {
        q[model.joint(f.joints[i]).q_index] = f.open[i] + t * (f.closed[i] - f.open[i]);
      }
    }
    return q;
  }

  // Grasp point: the fingertips' mid-closure centroid, centred where the open hand holds more.
  void GraspPoint() {
    // Grasp point: centroid of the fingertip points at mid closure (every finger half-way from open
    // to closed); a single fingertip closes against the palm, so the palm point joins it.
    std::vector<Vec3> mid = ctx.Tips(ClosureQ(0.5));
    if (mid.size() == 1) mid.push_back(ctx.p_TP);
    g = Vec3::Zero();
    for (const Vec3& p : mid) g += p;
    g /= static_cast<double>(mid.size());
    double rms = 0;
    for (const Vec3& p : mid) rms += (p - g).squaredNorm();
    rms = std::sqrt(rms / static_cast<double>(mid.size()));
    hand.notes.push_back("grasp point " + Vec(g) + " in '" + tip_name + "': centroid of the " +
                         std::to_string(mid.size()) + (ctx.tips.size() == 1 ? " fingertip and palm" : " fingertip") +
                         " points at mid closure (rms spread " + Mm(rms) + ")");

    // Centring: where more fingers close from one side (two fingers against a thumb) the centroid
    // leans toward them, and a ball there touches the others first. In the plane through g normal
    // to the approach, the point farthest from every link of the open hand (within the fingertips'
    // lateral spread) is taken when it holds a ball kCentringGain larger.
    {
      const VecX q_open = ClosureQ(0.0);
      const std::vector<Pose> X_BK_open = ctx.Fk(q_open);
      const Pose X_BT = X_BK_open[tip_link];
      auto clearance = [&](const Vec3& p_T) {
        double r = std::numeric_limits<double>::infinity();
        for (int k : hand.links) {
          if (geometry.has_geometry(k)) r = std::min(r, geometry.DistanceToPoint(k, X_BK_open[k], X_BT * p_T));
        }
        return r;
      };
      Vec3 a = g - ctx.p_TP;
      if (a.norm() > 1e-3) {
        a.normalize();
        const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
        double spread = 0;
        std::vector<Eigen::Vector2d> tips2;
        for (const Vec3& p : ctx.Tips(q_open)) {
          spread = std::max(spread, ((p - g) - (p - g).dot(a) * a).norm());
          tips2.emplace_back((p - g).dot(e1), (p - g).dot(e2));
        }
        const std::vector<Eigen::Vector2d> hull = ConvexHull2d(tips2);
        const double r0 = clearance(g);
        Vec3 best = g;
        double best_r = r0;
        constexpr int kGrid = 12;
        for (int i = -kGrid; i <= kGrid; ++i) {
          for (int j = -kGrid; j <= kGrid; ++j) {
            const Eigen::Vector2d uv = spread * Eigen::Vector2d(double(i) / kGrid, double(j) / kGrid);
            if (!InsideHull2d(hull, uv, 1e-3)) continue;  // enclosed by the open fingertips
            const Vec3 c = g + uv.x() * e1 + uv.y() * e2;
            const double r = clearance(c);
            if (r > best_r + 1e-9) {
              best_r = r;
              best = c;
            }
          }
        }
        if (best_r > kCentringGain * r0) {
          hand.notes.push_back("grasp point centred to " + Vec(best) + ": the open hand holds a ball of radius " +
                               Mm(best_r) + " there, " + Mm(r0) + " at the centroid");
          g = best;
        }
      }
    }
  }
  // Grasp frame: z from the palm point to the grasp point, y from the finger joint axes.
  void GraspFrame() {
    // z: palm point -> grasp point.
    z = g - ctx.p_TP;
    if (z.norm() < 1e-3) {
      hand.problems.push_back("hand at '" + tip_name + "': the grasp point " + Vec(g) +
                              " is within 1 mm of the palm point; no approach direction");
      z = Vec3::UnitZ();
    }
    z.normalize();

    // y: the actuated finger joints' axes at the open hand, oriented so that closing is a negative
    // rotation about y (the convention of the ARMAR-III GCP and the PR2 test profile), or z x the
    // closing motion of a prismatic jaw; summed and made orthogonal to z. A drive joint (no geometry
    // of its own) contributes its followers in its first driven branch.
    const VecX q_open = ClosureQ(0.0);
    const std::vector<Pose> X_BK_open = ctx.Fk(q_open);
    const Pose X_TB = X_BK_open[tip_link].inverse();
    Vec3 y_sum = Vec3::Zero();
    std::vector<Vec3> y_parts;  // each joint's contribution, in order
    auto add_axis = [&](const Joint& joint, double sense) {
      const Vec3 a_T = (X_TB * X_BK_open[joint.parent_link]).linear() * joint.X_PJ.linear() * joint.axis_J;
      // fingers close by a negative rotation about y; a prismatic jaw's closing motion is x
      y_parts.push_back(joint.type == JointType::kPrismatic ? Vec3(z.cross(sense * a_T)) : Vec3(-sense * a_T));
      y_sum += y_parts.back();
    };
    for (const FingerGuess& f : hand.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) {
        const Joint& joint = model.joint(f.joints[i]);
        const double sense = f.closed[i] > f.open[i] ? 1.0 : -1.0;
        bool own = false;
        for (int k : ctx.tips) {
          for (int a = k; a >= 0 && !own; a = model.link(a).parent_link) own = a == joint.child_link;
        }
        if (own) {
          add_axis(joint, sense);
          continue;
        }
        int first_branch = -1;
        for (int j : ctx.clamped_mimics) {
          const Joint& m = model.joint(j);
          if (m.q_index != joint.q_index) continue;
          const int b = tree.branch_of[m.child_link];
          if (first_branch < 0) first_branch = b;
          if (b == first_branch) add_axis(m, m.multiplier > 0 ? sense : -sense);
        }
      }
    }
    Vec3 y = y_sum - y_sum.dot(z) * z;
    if (y.norm() < 1e-6 * std::max(1.0, y_sum.norm()) || y.norm() < 1e-9) {
      // Opposite fingers that each close on their own (mirrored axes) cancel: the first one's axis.
      for (const Vec3& part : y_parts) {
        const Vec3 yp = part - part.dot(z) * z;
        if (yp.norm() > 1e-6 * std::max(1.0, part.norm())) {
          y = yp;
          hand.notes.push_back("grasp frame: the fingers' wrap axes cancel (opposite fingers closing on their own); y "
                               "from the first finger's axis");
          break;
        }
      }
    }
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
  }
  // max_grasp_radius from the largest ball on the grasp z axis.
  void Aperture() {
    const VecX q_open = ClosureQ(0.0);
    const std::vector<Pose> X_BK_open = ctx.Fk(q_open);
    const Pose X_TB = X_BK_open[tip_link].inverse();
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
  }
};

}  // namespace

HandGuess AnalyseHand(const RobotModel& model, const LinkGeometry& geometry, int tip_link, const VecX& q_rest,
                      const Vec3& facing_B) {
  Analysis a(model, geometry, tip_link, q_rest);
  a.HandLinksAndMimics();
  if (a.tree.roots.empty()) {
    AnalysePalmOnly(model, geometry, q_rest, facing_B, &a.hand);
    return a.hand;
  }
  a.PalmPoint();
  if (!a.CollectFingers()) return a.hand;
  a.ApproachAtRest();
  a.OpenAndClosed();
  if (!a.DropHeldJoints()) return a.hand;
  a.GraspPoint();
  a.GraspFrame();
  a.Aperture();
  return a.hand;
}

}  // namespace bigrasp
