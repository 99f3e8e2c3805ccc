#include "robot_setup/robot_check.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "collision/robot_collision.h"
#include "core/error.h"
#include "core/rng.h"
#include "core/strings.h"
#include "geometry/primitives.h"
#include "grasp/hand_collision.h"
#include "grasp/hand_model.h"
#include "grasp/wrench_space.h"
#include "planner/planner.h"
#include "raycast/ray_scene.h"

namespace bigrasp {
namespace {

std::string Cm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f cm", 1e2 * m);
  return buf;
}

// Branch (finger) of every hand link: the moving link right below a static one that it descends
// from, or -1 for static links.
std::vector<int> BranchOfLinks(const HandModel& hand) {
  std::vector<int> out(hand.num_links(), -1);
  for (int li = 0; li < hand.num_links(); ++li) {
    const HandLink& l = hand.links()[li];
    if (l.parent < 0) continue;
    out[li] = hand.links()[l.parent].parent < 0 ? li : out[l.parent];
  }
  return out;
}

// The planner's placement (PlaceOpenHand with its default options): the hand backed off along -z of
// G from X_OG0 until its open preshape is free of the object with the planner's clearance.
bool PlaceHand(const HandModel& hand, const MeshCollider& collider, const ClosingObject& object,
               const TriangleMesh& mesh_O, const Pose& X_OG0, Pose* X_OG, double* backoff) {
  const OpenHandClearance clearance(hand, object, mesh_O);
  return PlaceOpenHand(hand, collider, object.rays(), clearance, PlannerOptions{},
                       [&](double s) {
                         Pose X = X_OG0;
                         X.translation() -= s * X_OG0.linear().col(2);
                         return X;
                       },
                       X_OG, backoff);
}

TriangleMesh CylinderAlongY(double r, double len) {
  TriangleMesh out;
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  out.Append(MakeCylinder(r, len, 48), X);
  return out;
}

// Both hands' contacts on the test bar (rep->bar_closing) in one wrench space about O, the bar's
// farthest vertex as the torque reference: sets bar_force_closure and bar_epsilon, returns the former.
bool EvaluateBarGrasp(RobotCheckReport* rep) {
  std::vector<Contact> contacts;
  for (int h = 0; h < 2; ++h) {
    for (Contact c : rep->bar_closing[h].contacts) {
      c.hand = h;
      contacts.push_back(c);
    }
  }
  WrenchSpaceOptions wo;
  wo.compute_volume = false;
  double rho = 0;
  for (const Vec3& v : rep->bar_O.vertices) rho = std::max(rho, v.norm());
  const WrenchSpaceResult w = EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), rho, wo, nullptr);
  rep->bar_force_closure = w.force_closure;
  rep->bar_epsilon = w.epsilon;
  return w.force_closure;
}

// The open hand pressed by its palm (the planner's PlacePalm) on the face of mesh_O whose outward
// normal is -approach_O at p_O: the patch contacts as a closing result (fingers open).
bool PressPalm(const HandModel& hand, const TriangleMesh& mesh_O, const Vec3& p_O, const Vec3& approach_O,
               const Vec3& orientation_O, Pose* X_OG, ClosingResult* closing, std::string* why) {
  const MeshCollider collider(mesh_O);
  const ClosingObject object(mesh_O);
  GraspCandidate c;
  c.type = GraspCandidate::kPalm;
  c.p_OG = p_O;
  c.approach_O = approach_O;
  c.orientation_O = orientation_O;
  const PalmSurface palm = PalmSurface::Of(hand, PlannerOptions{}.palm.point_spacing);
  const PalmPlacement pp = PlacePalm(hand, palm, object.rays(), collider, c, 0.0, PlannerOptions{}.palm);
  *why = pp.why;
  *X_OG = pp.X_OG;
  const VecX q = hand.JointValues(hand.open());
  closing->hand_joint_values.assign(q.data(), q.data() + q.size());
  closing->finger_joint_values.assign(hand.open().data(), hand.open().data() + hand.open().size());
  closing->contacts = pp.contacts;
  closing->contact_hand_link = pp.contact_hand_link;
  return pp.ok;
}

// A palm-only hand (no finger): presses on the top face of test cubes (half-sizes kPalmCubes).
constexpr double kPalmCubes[] = {0.04, 0.08, 0.15};

void CheckPalmOnlyHand(const HandModel& hand, const std::string& name, HandCheck* hc,
                       std::vector<std::string>* warnings) {
  std::string last_why;
  for (double h : kPalmCubes) {
    HandTrial t;
    t.mesh_O = MakeBox(Vec3::Constant(2 * h));
    t.object = "palm on cube half-size " + Mm(h);
    std::string why;
    t.usable = PressPalm(hand, t.mesh_O, Vec3(0, 0, h), -Vec3::UnitZ(), Vec3::UnitX(), &t.X_OG, &t.closing, &why);
    if (!t.usable) {
      t.closing.contacts.clear();
      t.closing.contact_hand_link.clear();
      last_why = why;
    }
    if (!t.closing.contacts.empty()) t.fingers.push_back("palm");
    hc->best_contacts = std::max(hc->best_contacts, static_cast<int>(t.closing.contacts.size()));
    hc->trials.push_back(std::move(t));
  }
  if (hc->best_contacts < 2) {
    warnings->push_back(StrCat<3>("the palm of the ", name, " hand (palm-only) presses none of the test cubes with a "
                              "patch (", last_why, "): its grasp frame's z must be the palm's outward normal"));
  }
}

HandCheck CheckHand(const RobotProfile& profile, Side side, const RobotCheckOptions& options,
                    std::vector<std::string>* warnings) {
  const HandModel hand = HandModel::Build(profile, side);
  const std::string name = SideName(side);
  HandCheck hc;
  hc.side = side;
  hc.max_grasp_radius = profile.hand(side).max_grasp_radius;
  if (profile.hand(side).palm_only()) {
    hc.palm_only = true;
    CheckPalmOnlyHand(hand, name, &hc, warnings);
    return hc;
  }
  const std::vector<int> branch = BranchOfLinks(hand);
  std::set<int> branches;
  for (int li : hand.collision_links())
    if (branch[li] >= 0) branches.insert(branch[li]);
  hc.fingers = static_cast<int>(branches.size());

  // Reach: the finger surfaces' nearest approach to G's y axis over the closing motion (all groups
  // closing together, nothing stopping).
  hc.nearest_axis_distance = std::numeric_limits<double>::infinity();
  std::vector<Pose> X_GK;
  constexpr int kSteps = 40;
  for (int t = 0; t <= kSteps; ++t) {
    const VecX v = hand.open() + (hand.closed() - hand.open()) * (double(t) / kSteps);
    hand.LinkPosesAtFingers(v, &X_GK);
    for (int li : hand.collision_links()) {
      const HandLink& l = hand.links()[li];
      if (l.parent < 0) continue;
      for (const Vec3& p_K : l.samples_K) {
        const Vec3 p = X_GK[li] * p_K;
        const double d = std::hypot(p.x(), p.z());
        if (d < hc.nearest_axis_distance) {
          hc.nearest_axis_distance = d;
          hc.converge_z = p.z();
        }
      }
    }
  }
  // Open vs closed, per finger group: the first tenth of the closing motion should bring its
  // finger surfaces nearer to G's y axis (a fully closed hand may curl past the axis).
  for (int f = 0; f < hand.num_fingers(); ++f) {
    double mean[2] = {0, 0};
    int n = 0;
    for (int end = 0; end < 2; ++end) {
      VecX v = hand.open();
      if (end == 1) {
        for (int i : hand.finger(f)) v[i] = hand.open()[i] + 0.1 * (hand.closed()[i] - hand.open()[i]);
      }
      hand.LinkPosesAtFingers(v, &X_GK);
      n = 0;
      for (int li : hand.collision_links()) {
        const HandLink& l = hand.links()[li];
        if (l.parent < 0 || hand.finger_joints()[__builtin_ctzll(l.moved_by)].finger != f) continue;
        for (const Vec3& p_K : l.samples_K) {
          const Vec3 p = X_GK[li] * p_K;
          mean[end] += std::hypot(p.x(), p.z());
          ++n;
        }
      }
      if (n > 0) mean[end] /= n;
    }
    if (n > 0 && mean[1] > mean[0] + 1e-3) {
      hc.swapped_groups.push_back(hand.finger_name(f));
      warnings->push_back(StrCat<3>("open and closed look swapped for finger group '", hand.finger_name(f), "' of the ",
                                name, " hand: the first tenth of its closing motion moves its finger surfaces ",
                                Mm(mean[1] - mean[0]),
                                " away from the grasp frame's y axis (swap its 'open' and 'closed' values)"));
    }
  }

  // Test objects at the grasp frame.
  HandClosingWorkspace ws;
  for (double s : options.sizes) {
    const double r = s * hc.max_grasp_radius;
    for (int kind = 0; kind < 2; ++kind) {
      HandTrial t;
      t.mesh_O = kind == 0 ? CylinderAlongY(r, std::max(0.3, 8 * r)) : MakeBox(Vec3::Constant(2 * r));
      t.object = (kind == 0 ? "cylinder r " : "cube half-size ") + Mm(r);
      const MeshCollider collider(t.mesh_O);
      const ClosingObject object(t.mesh_O);
      t.usable = PlaceHand(hand, collider, object, t.mesh_O, Pose::Identity(), &t.X_OG, &t.backoff);
      if (t.usable) {
        CloseHandFast(hand, object, t.X_OG, &ws, &t.closing);
        std::set<std::string> touched;
        for (int li : t.closing.contact_hand_link)
          if (branch[li] >= 0) touched.insert(hand.links()[branch[li]].name);
        t.fingers.assign(touched.begin(), touched.end());
        hc.best_contacts = std::max(hc.best_contacts, static_cast<int>(t.closing.contacts.size()));
        hc.best_fingers = std::max(hc.best_fingers, static_cast<int>(t.fingers.size()));
      }
      hc.trials.push_back(std::move(t));
    }
  }

  // Plain-word warnings.
  bool any_usable = false, small_cylinder_touched = false, small_cylinder_tried = false;
  double smallest_untouched = 0.0;
  for (size_t k = 0; k < hc.trials.size(); ++k) {
    const HandTrial& t = hc.trials[k];
    any_usable = any_usable || t.usable;
    const double size = options.sizes[k / 2];
    if (k % 2 == 0 && size <= 0.5 && t.usable) {
      small_cylinder_tried = true;
      if (!t.closing.contacts.empty()) {
        small_cylinder_touched = true;
      } else if (smallest_untouched == 0.0) {
        smallest_untouched = size * hc.max_grasp_radius;
      }
    }
  }
  if (!any_usable) {
    warnings->push_back(StrCat<3>("the open ", name, " hand collides with every test object at every back-off up to 6 cm: "
                              "its fingers or palm reach the grasp frame's origin when open (is 'open' the open "
                              "hand? is the grasp frame inside the palm?)"));
  }
  const bool swapped = !hc.swapped_groups.empty();
  bool reach_warned = false;
  if (!swapped && small_cylinder_tried && !small_cylinder_touched) {
    reach_warned = true;
    const double beyond = -hc.converge_z;
    std::string where = beyond > 0 ? StrCat<3>("the grasp frame is ", Cm(beyond), " beyond the fingertips")
                                   : StrCat<3>("the fingertips converge ", Cm(-beyond), " beyond the grasp frame");
    warnings->push_back(StrCat<3>("no finger of the ", name, " hand reaches a cylinder of radius ", Mm(smallest_untouched),
                              ": ", where, " (the finger surfaces come no nearer than ", Mm(hc.nearest_axis_distance),
                              " to the grasp frame's y axis, at z = ", Cm(hc.converge_z),
                              " in the grasp frame); move the grasp frame to where the fingertips converge"));
  }
  if (swapped || reach_warned) {
    // (the warnings above explain the missing contacts)
  } else if (any_usable && hc.best_contacts == 0) {
    warnings->push_back(StrCat<3>("the ", name, " hand touches none of the test objects"));
  } else if (any_usable && hc.best_contacts == 1) {
    std::string why;
    for (int f = 0; f < hand.num_fingers(); ++f) {
      std::set<int> group_branches;
      for (int li : hand.collision_links()) {
        const HandLink& l = hand.links()[li];
        if (l.parent >= 0 && hand.finger_joints()[__builtin_ctzll(l.moved_by)].finger == f) group_branches.insert(branch[li]);
      }
      if (hand.coupling(f) == FingerCoupling::kRigid && group_branches.size() > 1)
        why += StrCat<3>("; finger group '", hand.finger_name(f), "' is \"coupling\": \"rigid\" and moves ",
                     group_branches.size(), " fingers: with the default adaptive coupling each closes until it touches");
    }
    warnings->push_back(StrCat<3>("the ", name, " hand stops after its first contact: at most ", hc.best_contacts,
                              " contact on every test object", why));
  } else if (any_usable && hc.fingers >= 2 && hc.best_fingers < 2) {
    warnings->push_back(StrCat<3>("only one finger of the ", name, " hand touches any test object: no opposing contact"));
  }
  if (hc.fingers < 2) {
    warnings->push_back(StrCat<3>("the ", name, " hand has ", hc.fingers,
                              " finger(s) with collision geometry; a grasp needs opposing contacts"));
  }
  return hc;
}

}  // namespace

RobotCheckReport CheckRobot(const RobotProfile& profile, const RobotCheckOptions& options) {
  RobotCheckReport rep;
  for (Side side : {Side::kLeft, Side::kRight})
    rep.hands[static_cast<int>(side)] = CheckHand(profile, side, options, &rep.warnings);

  const bool palm_only = profile.hand(Side::kLeft).palm_only() || profile.hand(Side::kRight).palm_only();
  if (palm_only) {
    // A palm-only hand: both palms squeeze a test box on opposite faces (left from -x, right from +x).
    constexpr double kHalf = 0.1;
    rep.bar_O = MakeBox(Vec3::Constant(2 * kHalf));
    rep.bar_is_box = true;
    const HandModel left = HandModel::Build(profile, Side::kLeft), right = HandModel::Build(profile, Side::kRight);
    std::string why_l, why_r;
    const bool ok_l = PressPalm(left, rep.bar_O, Vec3(-kHalf, 0, 0), Vec3::UnitX(), Vec3::UnitZ(), &rep.X_OL,
                                &rep.bar_closing[0], &why_l);
    const bool ok_r = PressPalm(right, rep.bar_O, Vec3(kHalf, 0, 0), -Vec3::UnitX(), Vec3::UnitZ(), &rep.X_OR,
                                &rep.bar_closing[1], &why_r);
    rep.bar_usable = ok_l && ok_r;
    if (rep.bar_usable) {
      if (!EvaluateBarGrasp(&rep))
        rep.warnings.push_back(StrCat<3>("the two palms pressing a ", Cm(2 * kHalf), " test box on opposite faces do not "
                                     "reach force closure (", rep.bar_closing[0].contacts.size(), " + ",
                                     rep.bar_closing[1].contacts.size(), " contacts)"));
    } else {
      rep.warnings.push_back(StrCat<3>("the palms cannot press a ", Cm(2 * kHalf), " test box on opposite faces (left: ",
                                   ok_l ? "ok" : why_l, ", right: ", ok_r ? "ok" : why_r, ")"));
    }
  }
  // Both hands on a bar along O's x, approaching from above (left) and below (right).
  if (!palm_only) {
    const double r = 0.6 * std::min(profile.hand(Side::kLeft).max_grasp_radius,
                                    profile.hand(Side::kRight).max_grasp_radius);
    Pose X = Pose::Identity();
    X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
    rep.bar_O.Append(MakeCylinder(r, 0.6, 48), X);
    const MeshCollider collider(rep.bar_O);
    const ClosingObject object(rep.bar_O);
    Pose X_OL0 = Pose::Identity(), X_OR0 = Pose::Identity();
    // G: y along the bar (the wrap axis), z into the bar.
    X_OL0.linear().col(1) = Vec3::UnitX();
    X_OL0.linear().col(2) = -Vec3::UnitZ();
    X_OL0.linear().col(0) = Vec3::UnitX().cross(-Vec3::UnitZ());
    X_OL0.translation() = Vec3(-0.15, 0, 0);
    X_OR0.linear().col(1) = Vec3::UnitX();
    X_OR0.linear().col(2) = Vec3::UnitZ();
    X_OR0.linear().col(0) = Vec3::UnitX().cross(Vec3::UnitZ());
    X_OR0.translation() = Vec3(0.15, 0, 0);
    const HandModel left = HandModel::Build(profile, Side::kLeft), right = HandModel::Build(profile, Side::kRight);
    double b;
    rep.bar_usable = PlaceHand(left, collider, object, rep.bar_O, X_OL0, &rep.X_OL, &b) &&
                     PlaceHand(right, collider, object, rep.bar_O, X_OR0, &rep.X_OR, &b);
    if (rep.bar_usable) {
      HandClosingWorkspace ws;
      CloseHandFast(left, object, rep.X_OL, &ws, &rep.bar_closing[0]);
      CloseHandFast(right, object, rep.X_OR, &ws, &rep.bar_closing[1]);
      if (!EvaluateBarGrasp(&rep))
        rep.warnings.push_back(StrCat<3>("the two hands do not reach force closure on a test bar of radius ", Mm(r), " (",
                                     rep.bar_closing[0].contacts.size(), " + ", rep.bar_closing[1].contacts.size(),
                                     " contacts)"));
    } else {
      rep.warnings.push_back(StrCat<3>("the open hands collide with a test bar of radius ", Mm(r),
                                   " at every back-off up to 6 cm"));
    }
  }

  // Self-collision: the default pose and random samples (hands open).
  {
    const RobotModel& model = profile.model();
    const RobotCollisionModel robot = RobotCollisionModel::FromProfile(profile);
    auto pair_name = [&](const CollisionPair& c) {
      std::string a = model.link(std::min(c.body_a, c.body_b)).name, b = model.link(std::max(c.body_a, c.body_b)).name;
      return std::make_pair(a, b);
    };
    {
      RobotCollisionState st(robot);
      st.SetConfiguration(profile.OpenHandsQ());
      std::set<std::pair<std::string, std::string>> pairs;
      for (const CollisionPair& c : st.SelfCollisionPairs()) pairs.insert(pair_name(c));
      rep.default_pose_pairs.assign(pairs.begin(), pairs.end());
    }
    rep.samples = std::max(0, options.self_collision_samples);
    // Only the joints the planner moves are drawn (the arms chain, the robot-pose chain; the hands
    // open): legs and head stay at the default pose, as in `robot init`'s sampling.
    std::set<int> moved_set;
    for (const Chain& c : {profile.ArmsChain(), profile.BaseChain()}) moved_set.insert(c.q_indices().begin(), c.q_indices().end());
    const std::vector<int> moved(moved_set.begin(), moved_set.end());
    rep.sampled_joints = static_cast<int>(moved.size());
    if (rep.samples > 0) {
      const int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
      tbb::task_arena arena(std::max(1, threads));
      std::vector<std::vector<std::pair<std::string, std::string>>> hits(rep.samples);
      tbb::enumerable_thread_specific<std::unique_ptr<RobotCollisionState>> states;
      arena.execute([&] {
        tbb::parallel_for(0, rep.samples, [&](int i) {
          auto& st = states.local();
          if (!st) st = std::make_unique<RobotCollisionState>(robot);
          Rng rng = Rng::ForStream(options.seed, static_cast<uint64_t>(i));
          VecX q = profile.OpenHandsQ();
          for (int k : moved) q[k] = rng.Uniform(model.q_lower()[k], model.q_upper()[k]);
          for (Side s : {Side::kLeft, Side::kRight}) profile.SetHandClosure(s, 0.0, &q);
          st->SetConfiguration(q);
          std::set<std::pair<std::string, std::string>> pairs;
          for (const CollisionPair& c : st->SelfCollisionPairs()) pairs.insert(pair_name(c));
          hits[i].assign(pairs.begin(), pairs.end());
        });
      });
      std::map<std::pair<std::string, std::string>, int> count;
      for (const auto& h : hits) {
        rep.samples_colliding += !h.empty();
        for (const auto& p : h) ++count[p];
      }
      rep.worst_pairs.assign(count.begin(), count.end());
      std::stable_sort(rep.worst_pairs.begin(), rep.worst_pairs.end(),
                       [](const auto& a, const auto& b) { return a.second > b.second; });
      const double share = double(rep.samples_colliding) / rep.samples;
      if (share > 0.5) {
        std::string list;
        for (size_t i = 0; i < rep.worst_pairs.size() && i < 3; ++i)
          list += StrCat<3>(i ? ", " : "", rep.worst_pairs[i].first.first, " / ", rep.worst_pairs[i].first.second, " (",
                        std::lround(100.0 * rep.worst_pairs[i].second / rep.samples), " %)");
        rep.warnings.push_back(StrCat<3>(std::lround(100 * share), " % of ", rep.samples,
                                     " random configurations are in self-collision; most often ", list,
                                     share > 0.9 ? ": pairs that always touch are missing from the ignored pairs "
                                                   "(`bigrasp robot init` computes them)"
                                                 : ""));
      }
    }
  }

  // The default pose's colliding pairs: a pair that also collides in most random configurations is
  // a geometry overlap the profile must ignore; pairs that rarely collide elsewhere make the default
  // pose a colliding pose (YuMi's zero has its arms folded into each other), not a profile error.
  bool default_pose_fails = false;
  if (!rep.default_pose_pairs.empty()) {
    std::map<std::pair<std::string, std::string>, int> count(rep.worst_pairs.begin(), rep.worst_pairs.end());
    std::string overlaps, posed;
    int n_overlaps = 0, n_posed = 0;
    for (const auto& pr : rep.default_pose_pairs) {
      const int c = count.count(pr) ? count.at(pr) : 0;
      const bool overlap = rep.samples == 0 || c >= 0.5 * rep.samples;
      std::string& list = overlap ? overlaps : posed;
      int& n = overlap ? n_overlaps : n_posed;
      if (n < 5)
        list += StrCat<3>(n ? ", " : "", pr.first, " / ", pr.second,
                      rep.samples ? StrCat<3>(" (", std::lround(100.0 * c / rep.samples), " % of the samples)") : "");
      ++n;
    }
    if (n_overlaps > 0) {
      default_pose_fails = true;
      rep.warnings.push_back(StrCat<3>("the default pose (zero joints, open hands) is in self-collision: ", overlaps,
                                   n_overlaps > 5 ? StrCat<3>(" and ", n_overlaps - 5, " more") : "",
                                   "; pairs that collide in most configurations overlap by construction: ignore them "
                                   "in collision.ignore_pairs or an SRDF (`bigrasp robot init` computes them)"));
    }
    if (n_posed > 0) {
      rep.warnings.push_back(StrCat<3>("note: the default pose (zero joints, open hands) is itself a colliding pose: ",
                                   posed, n_posed > 5 ? StrCat<3>(" and ", n_posed - 5, " more") : "",
                                   "; these pairs rarely collide elsewhere, so they stay checked"));
    }
  }

  bool hands_ok = true;
  for (const HandCheck& h : rep.hands) hands_ok = hands_ok && h.best_contacts >= 2 && (h.fingers < 2 || h.best_fingers >= 2);
  const bool self_ok = !default_pose_fails && (rep.samples == 0 || rep.samples_colliding < 0.9 * rep.samples);
  rep.ok = hands_ok && rep.bar_force_closure && self_ok;
  return rep;
}

}  // namespace bigrasp
