// Whole-body solve (paper Sec. V, the online whole-body IK): SolveWholeBody moves the base chain and
// the arms' Center of Arms toward each other for one stored grasp and object pose, verifies the
// result by FK, and runs the final collision check (collision/scene_collision.h, kHeld) over the
// start poses; LoadObjectMesh gives that check its object mesh. API: query.h.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "collision/scene_collision.h"
#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "geometry/mesh_repair.h"
#include "kinematics/ik.h"
#include "planner/bimanual_kinematics.h"
#include "query/query.h"

namespace bigrasp::query {

const char* SolveStatusName(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kInCollision: return "in_collision";
    case SolveStatus::kNotReached: break;
  }
  return "not_reached";
}

TriangleMesh LoadObjectMesh(const db::ObjectRecord& object, const std::string& override_path) {
  const std::string path = override_path.empty() ? object.mesh_path : override_path;
  if (path.empty())
    Fail("query --solve: object '", object.name, "' has no mesh path in the database; pass --object-mesh PATH",
         " or --no-collision-check");
  MeshLoadOptions lo;
  lo.scale = object.scale > 0 ? object.scale : 1.0;
  try {
    // Only the collision check reads it (unsigned, winding-blind): the default repair's filled
    // holes are what a new run plans against.
    return LoadRepairedMesh(path, lo, MeshRepairOptions{});
  } catch (const Error& e) {
    Fail("query --solve: object '", object.name, "': ", e.what(),
         override_path.empty() ? " (mesh path from the database; pass --object-mesh PATH or --no-collision-check)"
                               : " (--object-mesh)");
  }
}

namespace {

// Interpolated pose between a and b at t in [0, 1] (translation lerp, rotation slerp).
Pose Interpolate(const Pose& a, const Pose& b, double t) {
  Pose X = Pose::Identity();
  X.translation() = (1 - t) * a.translation() + t * b.translation();
  X.linear() = Quat(a.linear()).slerp(t, Quat(b.linear())).toRotationMatrix();
  return X;
}

struct SolveContext {
  const RobotProfile& profile;
  BimanualChains chains;
  Chain base;
  BimanualWorkspace bws;
  ChainWorkspace base_ws;
  explicit SolveContext(const RobotProfile& p)
      : profile(p), chains(BimanualChains::FromProfile(p)), base(p.BaseChain()), bws(chains),
        base_ws(base) {}
};

// Moves the arms' Center of Arms from X_OC_from to X_OC_to in steps; *X_OC_reached is the last
// pose the arms could follow. Returns true if the whole path was followed.
bool MoveArmsToward(SolveContext& c, const db::GraspRecord& g, const Pose& X_OC_from,
                    const Pose& X_OC_to, const SolveOptions& o, VecX* q_robot, Pose* X_OC_reached) {
  const Pose X_OL = g.X_OL.ToPose(), X_OR = g.X_OR.ToPose();
  const int n = std::max({1, static_cast<int>(std::ceil(TranslationDistance(X_OC_from, X_OC_to) / o.step_translation)),
                          static_cast<int>(std::ceil(RotationAngle(X_OC_from, X_OC_to) / o.step_rotation))});
  ArmResolveOptions ro;
  *X_OC_reached = X_OC_from;
  for (int i = 1; i <= n; ++i) {
    const Pose X_OC_i = Interpolate(X_OC_from, X_OC_to, static_cast<double>(i) / n);
    if (!ResolveArmsForCenterOfArms(c.chains, X_OL, X_OR, X_OC_i, ro, c.bws, q_robot)) return false;
    *X_OC_reached = X_OC_i;
  }
  return true;
}

void Verify(const SolveContext& c, const db::GraspRecord& g, const Pose& X_BO, const SolveOptions& o,
            WholeBodySolution* s) {
  const RobotModel& model = c.profile.model();
  const std::vector<Pose> X_BK = model.ForwardKinematics(s->q_robot, s->joint_overrides);
  const Pose X_BL = c.profile.X_BG(Side::kLeft, X_BK), X_BR = c.profile.X_BG(Side::kRight, X_BK);
  const Pose X_BL_goal = X_BO * g.X_OL.ToPose(), X_BR_goal = X_BO * g.X_OR.ToPose();
  s->left_position_error = TranslationDistance(X_BL, X_BL_goal);
  s->left_rotation_error = RotationAngle(X_BL, X_BL_goal);
  s->right_position_error = TranslationDistance(X_BR, X_BR_goal);
  s->right_rotation_error = RotationAngle(X_BR, X_BR_goal);
  const Pose X_BC = X_BK[model.LinkIndex(c.profile.center_of_arms_link())];
  const Pose X_BC_stored = X_BO * g.X_OC.ToPose();
  s->coa_shift_position = TranslationDistance(X_BC, X_BC_stored);
  s->coa_shift_rotation = RotationAngle(X_BC, X_BC_stored);
  const bool ok = s->left_position_error <= o.tol_position && s->right_position_error <= o.tol_position &&
                  s->left_rotation_error <= o.tol_rotation && s->right_rotation_error <= o.tol_rotation &&
                  model.WithinLimits(s->q_robot, 1e-9);
  s->status = ok ? SolveStatus::kSolved : SolveStatus::kNotReached;
  s->joints.clear();
  for (int i = 0; i < model.num_q(); ++i) s->joints[model.q_names()[i]] = s->q_robot[i];
  for (const JointOverride& ov : s->joint_overrides) s->joints[model.joint(ov.joint).name] = ov.value;
}

double TotalError(const WholeBodySolution& s) {
  return s.left_position_error + s.right_position_error +
         0.1 * (s.left_rotation_error + s.right_rotation_error);
}

}  // namespace

WholeBodySolution SolveWholeBody(const RobotProfile& profile, const db::GraspRecord& g,
                                 const Pose& X_BO, const SolveOptions& o, const SceneCollision* collision) {
  if (o.starts < 1) Fail("solve grasp ", g.id, ": starts must be >= 1 (got ", o.starts, ")");
  SolveContext c(profile);
  JointOverrides stored_overrides;  // decoupled mimic finger joints, as stored
  const VecX q_stored =
      profile.ConfigurationFromJoints(g.joints, "solve grasp " + std::to_string(g.id), &stored_overrides);
  bool stored_fingers = true;
  for (Side side : {Side::kLeft, Side::kRight})
    for (const FingerSpec& f : profile.hand(side).fingers)
      for (const std::string& j : f.joints) stored_fingers = stored_fingers && g.joints.count(j) > 0;
  const Pose X_OB = X_BO.inverse();
  const Pose X_OL = g.X_OL.ToPose();
  std::optional<SceneCollisionWorkspace> collision_ws;
  if (collision) collision_ws.emplace(*collision);

  IkOptions ik;
  ik.max_iterations = 400;
  ik.iterations_per_attempt = 80;
  ik.use_start = true;

  // Start poses of the arms' Center of Arms: the stored one, then the cluster's axis end points
  // and a few interior probes (so a body pose outside the stored centre's neighbourhood is found).
  // With a collision scene, a verified but colliding start keeps the search going (another start
  // pose of the arms' C and another base IK stream give another body configuration).
  const std::vector<Vec6> starts = ProbeOffsets(o.starts, o.seed);
  auto rank = [](SolveStatus st) {
    return st == SolveStatus::kSolved ? 2 : st == SolveStatus::kInCollision ? 1 : 0;
  };
  WholeBodySolution best;
  best.grasp_id = g.id;
  bool have_best = false;
  int tried = 0, colliding = 0;
  for (size_t si = 0; si < starts.size(); ++si) {
    ++tried;
    VecX q = q_stored;
    Pose X_OC_arm = CenterOfArmsInObject(c.chains, X_OL, q, c.bws);
    if (si > 0) {
      Vec6 u = 0.7 * starts[si];  // stay inside the cluster
      Pose X_OC_start = ProbePose(X_OC_arm, g.cluster_extents, u);
      Pose reached;
      MoveArmsToward(c, g, X_OC_arm, X_OC_start, o, &q, &reached);
      X_OC_arm = reached;
    }
    VecX q_base = VecX::Zero(c.base.dof());
    Rng rng = Rng::ForStream(o.seed, si);
    int rounds = 0;
    for (; rounds < o.max_rounds; ++rounds) {
      SolveIk(c.base, X_BO * X_OC_arm, ik, rng, c.base_ws, &q_base);
      const Pose X_OC_body = X_OB * ChainForward(c.base, q_base, c.base_ws);
      if (TranslationDistance(X_OC_body, X_OC_arm) < 1e-6 && RotationAngle(X_OC_body, X_OC_arm) < 1e-6) break;
      Pose reached;
      const bool all = MoveArmsToward(c, g, X_OC_arm, X_OC_body, o, &q, &reached);
      const bool moved = TranslationDistance(reached, X_OC_arm) > 1e-9 || RotationAngle(reached, X_OC_arm) > 1e-9;
      X_OC_arm = reached;
      if (all) break;
      if (!moved) break;
      ik.use_start = true;
    }
    WholeBodySolution s;
    s.grasp_id = g.id;
    s.q_robot = q;
    s.joint_overrides = stored_overrides;
    c.base.ToRobotQ(q_base, &s.q_robot);
    s.rounds = rounds + 1;
    Verify(c, g, X_BO, o, &s);
    if (collision && s.status == SolveStatus::kSolved) {
      s.collision_checked = true;
      s.collisions =
          collision->CollidingPairs(s.q_robot, s.joint_overrides, X_OB, SceneCollision::kHeld, *collision_ws);
      if (!s.collisions.empty()) {
        s.status = SolveStatus::kInCollision;
        ++colliding;
      }
    }
    bool better = !have_best || rank(s.status) > rank(best.status);
    if (have_best && s.status == best.status) {
      better = s.status == SolveStatus::kInCollision
                   ? (s.collisions.size() < best.collisions.size() ||
                      (s.collisions.size() == best.collisions.size() && TotalError(s) < TotalError(best)))
                   : TotalError(s) < TotalError(best);
    }
    if (better) {
      best = std::move(s);
      have_best = true;
    }
    if (best.status == SolveStatus::kSolved) break;
  }
  best.stored_fingers = stored_fingers;
  best.starts_tried = tried;
  best.colliding_starts = colliding;
  return best;
}

}  // namespace bigrasp::query
