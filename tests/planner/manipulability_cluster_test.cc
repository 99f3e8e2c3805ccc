#include "planner/manipulability_cluster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/pose.h"
#include "planner/planner_test_util.h"

namespace bigrasp {
namespace {

TEST(ClusterVolume, EllipsoidFormula) {
  std::array<double, 12> e{};
  e.fill(1.0);  // semi-axes 1: the unit 6-ball
  EXPECT_NEAR(ClusterVolume(e), M_PI * M_PI * M_PI / 6.0, 1e-12);
  e[4] = e[5] = 0.0;  // no motion along z
  EXPECT_EQ(ClusterVolume(e), 0.0);
  e.fill(0.5);
  e[0] = 0.0;  // one-sided along x: semi-axis 0.25
  EXPECT_NEAR(ClusterVolume(e), M_PI * M_PI * M_PI / 6.0 * 0.25 * std::pow(0.5, 5), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Independent reference of the cluster's definition (manipulability_cluster.h): C moves along one
// of its local axes, continuously from the grasp configuration, and at every point of the way each
// arm must hold its hand on its grasp (position within ik.tol_position, rotation within
// ik.tol_rotation: the tolerances that define "on the grasp" for the cluster code) with every joint
// within its limits. Written without the library's IK, Jacobian or chain FK: forward kinematics of
// the whole robot (RobotModel::ForwardKinematics), a central finite-difference Jacobian of the pose
// error, and a Levenberg-Marquardt step on the joints that are free (a joint on a limit whose step
// would push it out is fixed for that step). One Solve is one local move from the configuration
// given; the test chains them where it follows C (below).
// ---------------------------------------------------------------------------------------------
class ReferenceTracker {
 public:
  ReferenceTracker(const RobotProfile& profile, const Chain& chain, const IkOptions& tol)
      : model_(profile.model()),
        from_(model_.LinkIndex(chain.from_link())),
        to_(model_.LinkIndex(chain.to_link())),
        X_FA_(chain.X_FA()),
        X_TB_(chain.X_TB()),
        idx_(chain.q_indices()),
        lo_(chain.lower()),
        hi_(chain.upper()),
        tol_p_(tol.tol_position),
        tol_r_(tol.tol_rotation),
        max_iterations_(tol.max_iterations) {}

  // X_CG of the arm's grasp frame G (L or R) in C at robot configuration q.
  Pose Fk(const VecX& q) const {
    model_.ForwardKinematics(q, &X_BK_);
    return (X_BK_[from_] * X_FA_).inverse() * (X_BK_[to_] * X_TB_);
  }

  // Error (position m, rotation vector rad) of FK(q) from X_target, expressed in C. Rotation rows
  // are scaled by tol_p / tol_r so that one unit of either part is equally far from its tolerance.
  Vec6 Error(const VecX& q, const Pose& X_target) const {
    const Pose X = Fk(q);
    Vec6 e;
    e.head<3>() = X_target.translation() - X.translation();
    const Eigen::AngleAxisd aa(X_target.linear() * X.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis() * (tol_p_ / tol_r_);
    return e;
  }
  bool OnTarget(const Vec6& e) const {
    return e.head<3>().norm() <= tol_p_ && e.tail<3>().norm() * (tol_r_ / tol_p_) <= tol_r_;
  }

  // Moves this arm's joints in *q so that FK = X_target, starting from *q. True on success (then *q
  // holds the solution, within limits); false leaves *q unchanged.
  bool Solve(const Pose& X_target, VecX* q) const {
    const int n = static_cast<int>(idx_.size());
    VecX x = *q;
    Vec6 e = Error(x, X_target);
    double cost = e.squaredNorm();
    double lambda = 1e-6;  // m^2
    MatX J(6, n);
    for (int it = 0; it < max_iterations_; ++it) {
      if (OnTarget(e)) {
        *q = x;
        return true;
      }
      // Central differences, h = 1e-6 rad: truncation O(h^2) and rounding O(eps / h) are both below
      // 1e-9 of the Jacobian's O(1) entries, far below what LM needs.
      constexpr double h = 1e-6;
      for (int j = 0; j < n; ++j) {
        VecX a = x, b = x;
        a[idx_[j]] += h;
        b[idx_[j]] -= h;
        J.col(j) = (Error(a, X_target) - Error(b, X_target)) / (2 * h);
      }
      bool improved = false;
      while (lambda < 1e6 && !improved) {
        // Active set: solve, then fix the joints on a limit that the step pushes out, and re-solve.
        std::vector<bool> fixed(n, false);
        VecX dq(n);
        for (int pass = 0; pass <= n; ++pass) {
          MatX Jf = J;
          for (int j = 0; j < n; ++j)
            if (fixed[j]) Jf.col(j).setZero();
          const MatX A = Jf.transpose() * Jf + lambda * MatX::Identity(n, n);
          dq = -A.ldlt().solve(Jf.transpose() * e);  // J is d(error)/dq: step against it
          bool changed = false;
          for (int j = 0; j < n; ++j) {
            const double v = x[idx_[j]];
            if (!fixed[j] && ((v <= lo_[j] && dq[j] < 0) || (v >= hi_[j] && dq[j] > 0))) {
              fixed[j] = true;
              changed = true;
            }
          }
          if (!changed) break;
        }
        VecX y = x;
        for (int j = 0; j < n; ++j) y[idx_[j]] = std::clamp(x[idx_[j]] + dq[j], lo_[j], hi_[j]);
        const Vec6 ey = Error(y, X_target);
        if (ey.squaredNorm() < cost) {
          x = y;
          e = ey;
          cost = ey.squaredNorm();
          lambda = std::max(1e-9, lambda / 10);
          improved = true;
        } else {
          lambda *= 10;
        }
      }
      if (!improved) break;  // a constrained minimum above the tolerance: blocked
    }
    if (!OnTarget(e)) return false;
    *q = x;
    return true;
  }

 private:
  const RobotModel& model_;
  int from_, to_;
  Pose X_FA_, X_TB_;
  std::vector<int> idx_;
  VecX lo_, hi_;
  double tol_p_, tol_r_;
  int max_iterations_;
  mutable std::vector<Pose> X_BK_;
};

// The Center of Arms moved along its local axis `axis` (0-2 translation x, y, z in m; 3-5 rotation
// about x, y, z in rad) by `t`: X_OC * (t e_axis, I) or X_OC * (0, Rot(e_axis, t)).
Pose MovedCenter(const Pose& X_OC, int axis, double t) {
  Pose D = Pose::Identity();
  if (axis < 3) {
    D.translation()[axis] = t;
  } else {
    D.linear() = Eigen::AngleAxisd(t, Vec3::Unit(axis - 3)).toRotationMatrix();
  }
  return X_OC * D;
}

// Both arms re-solved for C at `t` along `axis`, from *q (unchanged on failure).
bool ResolveBoth(const ReferenceTracker& left, const ReferenceTracker& right, const Pose& X_OL,
                 const Pose& X_OR, const Pose& X_OC, int axis, double t, VecX* q) {
  const Pose X_CO = MovedCenter(X_OC, axis, t).inverse();
  VecX x = *q;
  if (!left.Solve(X_CO * X_OL, &x) || !right.Solve(X_CO * X_OR, &x)) return false;
  *q = x;
  return true;
}

// What the test checks, for every extent e of every cluster, using the search's own record of its
// moves (ClusterObserver) only for the configurations it started from, never for a verdict:
// - The record is the search of the extents' definition: the accepted moves form one chain from
//   (0, q_robot) to (e, q_e), each move starting at the previous one's end configuration.
// - (a) e is reachable: every accepted configuration holds both hands on their grasps at the moved
//   C, measured with the whole-robot FK (RobotModel, not the chains), within the IK tolerances and
//   the joint limits; and the reference solver, started where the search started the move, makes
//   the same move (the move is a local one for an independent solver too).
// - (b) blocked just beyond (e below the search cap): the search records a failed move to e + h_B
//   (h_B = step / 2^bisections, its resolution), and the reference, started from the search's own
//   configuration q_e at e (the same posture: the arms are 7-DoF, so where C is blocked depends on
//   which of the arms' self-motion postures they are in, and a reference following its own path
//   drifts to another posture and another block), advancing C on a grid of g = h_B / 16 from e,
//   stops before the first grid point past e + h_B: its boundary lies in [e, e + h_B + g).
//   Why e + h_B itself may be reached: the search stepped to e + h_B in one move from a point
//   <= e, and a fixed-step local solve fails when the target lies just before a fold of the arm's
//   solution branch (a joint limit or singularity where the joint motion per unit of C motion grows
//   without bound), while a fine continuation still follows the branch to the fold. The check
//   allows that (a boundary in the grid cell [e + h_B, e + h_B + g)) and nothing beyond: a failed
//   target more than one grid step g short of the reference's boundary fails the check.
// At the search cap there is no failed move (the search stopped): only (a).
TEST(ManipulabilityCluster, ExtentsAreReachableAndBlockedJustBeyond) {
  const RobotProfile profile = RobotProfile::Load(testing::Armar3Profile());
  const RobotModel& model = profile.model();
  const BimanualChains chains = BimanualChains::FromProfile(profile);
  BimanualWorkspace ws(chains);
  ClusterOptions opt;
  const IkOptions& tol = opt.resolve.ik;
  const ReferenceTracker left(profile, chains.left, tol);
  const ReferenceTracker right(profile, chains.right, tol);
  // The whole-robot FK and the chain FK the search uses agree to 1e-12 m / rad
  // (ChainTest.ChainsEqualTreeForwardKinematics): a solution within tolerance by one is within
  // tolerance + 1e-9 by the other.
  constexpr double kFkAgreement = 1e-9;
  constexpr int kGridPerResolution = 16;  // g = h_B / 16
  Rng rng(21);
  constexpr int kConfigurations = 6;
  int positive = 0, blocked = 0, capped = 0, fold_ties = 0;
  for (int i = 0; i < kConfigurations; ++i) {
    const auto r = testing::MakeRandomBimanual(profile, chains, rng);
    std::vector<std::vector<ClusterTrial>> trials(12);
    std::vector<std::vector<VecX>> q_from(12), q_to(12);  // copies: the trial's pointers expire
    const ManipulabilityCluster c = ComputeManipulabilityCluster(
        chains, r.X_OL, r.X_OR, r.q_robot, opt, {}, ws, [&](const ClusterTrial& t) {
          trials[t.extent].push_back(t);
          q_from[t.extent].push_back(*t.q_from);
          q_to[t.extent].push_back(t.q_to ? *t.q_to : VecX());
        });
    positive += c.volume > 0;
    // X_OC from the reference FK (not CenterOfArmsInObject): X_OC = X_OL * X_CL^-1.
    const Pose X_OC = r.X_OL * left.Fk(r.q_robot).inverse();
    for (int k = 0; k < 12; ++k) {
      const int axis = k / 2;
      const double sign = (k % 2) ? 1.0 : -1.0;
      const bool rot = axis >= 3;
      const double step = rot ? opt.step_rotation : opt.step_translation;
      const double max = rot ? opt.max_rotation : opt.max_translation;
      const double cap = std::floor(max / step + 1e-9) * step;
      const double h_B = step / std::pow(2.0, opt.bisections);
      const double e = c.extents[k];
      const std::string where = "configuration " + std::to_string(i) + " extent " +
                                std::to_string(k) + " = " + std::to_string(e);
      ASSERT_GE(e, 0.0) << where;
      ASSERT_LE(e, cap) << where;
      ASSERT_FALSE(trials[k].empty()) << where;
      // The chain of accepted moves, and (a) on each of them.
      double t_good = 0.0;
      VecX q_good = r.q_robot;
      bool failed_beyond = false;
      for (size_t n = 0; n < trials[k].size(); ++n) {
        const ClusterTrial& t = trials[k][n];
        const std::string move =
            where + " move " + std::to_string(t.t_from) + " -> " + std::to_string(t.t_to);
        ASSERT_EQ(t.t_from, t_good) << move;
        ASSERT_EQ(q_from[k][n], q_good) << move;
        ASSERT_GT(t.t_to, t.t_from) << move;
        if (!t.q_to) {
          failed_beyond |= std::abs(t.t_to - (e + h_B)) <= 1e-12;
          continue;
        }
        const VecX& q = q_to[k][n];
        EXPECT_TRUE(model.WithinLimits(q, 0.0)) << move;
        const Pose X_CO = MovedCenter(X_OC, axis, sign * t.t_to).inverse();
        // Each arm's grasp frame G (L or R) at the moved C: X_CG(q) against X_CO * X_OG.
        for (const auto& [arm, X_OG] : {std::pair{&left, r.X_OL}, std::pair{&right, r.X_OR}}) {
          const Pose X_CG = arm->Fk(q), X_CG_goal = X_CO * X_OG;
          EXPECT_LE(TranslationDistance(X_CG, X_CG_goal), tol.tol_position + kFkAgreement) << move;
          EXPECT_LE(RotationAngle(X_CG, X_CG_goal), tol.tol_rotation + kFkAgreement) << move;
        }
        VecX q_reference = q_good;
        EXPECT_TRUE(
            ResolveBoth(left, right, r.X_OL, r.X_OR, X_OC, axis, sign * t.t_to, &q_reference))
            << move << ": the reference does not make this move";
        t_good = t.t_to;
        q_good = q;
      }
      EXPECT_EQ(t_good, e) << where << ": the extent is not the end of the accepted moves";
      if (e == cap) {
        ++capped;  // limited by the search cap, not by a block: there is no "beyond" to check
        continue;
      }
      ++blocked;
      // (b) the search's verdict, and the reference's boundary from the search's posture at e.
      EXPECT_TRUE(failed_beyond) << where << ": no failed move to e + h_B";
      const double g = h_B / kGridPerResolution;
      VecX q = q_good;
      int reached = 0;  // grid points e + j g reached, j = 1, 2, ...
      while (reached <= kGridPerResolution && ResolveBoth(left, right, r.X_OL, r.X_OR, X_OC, axis,
                                                          sign * (e + (reached + 1) * g), &q))
        ++reached;
      EXPECT_LE(reached, kGridPerResolution)
          << where << ": the reference continues past e + h_B = " << e + h_B << " (to "
          << e + reached * g << ")";
      fold_ties += reached == kGridPerResolution;
    }
  }
  std::printf(
      "clusters: %d of %d with positive volume; extents: %d blocked, %d at the search cap; the "
      "reference reaches the failed target e + h_B (a fold within h_B / %d beyond it) on %d\n",
      positive, kConfigurations, blocked, capped, kGridPerResolution, fold_ties);
  // The six inputs (arms halfway between a random configuration and mid-range, so inside the limits
  // on every joint) give 6 positive clusters; every one is required, so that a regression zeroing
  // any axis of any of them fails here even where the reference would agree with it.
  EXPECT_EQ(positive, kConfigurations);
  // Both kinds of extent are exercised.
  EXPECT_GT(blocked, 0);
  EXPECT_GT(capped, 0);
}

TEST(ManipulabilityCluster, InfeasibleEverywhereGivesZeroVolume) {
  const RobotProfile profile = RobotProfile::Load(testing::Armar3Profile());
  const BimanualChains chains = BimanualChains::FromProfile(profile);
  BimanualWorkspace ws(chains);
  Rng rng(22);
  const auto r = testing::MakeRandomBimanual(profile, chains, rng);
  const ManipulabilityCluster c = ComputeManipulabilityCluster(
      chains, r.X_OL, r.X_OR, r.q_robot, ClusterOptions{}, [](const VecX&) { return false; }, ws);
  EXPECT_EQ(c.volume, 0.0);
  for (double e : c.extents) EXPECT_EQ(e, 0.0);
}

}  // namespace
}  // namespace bigrasp
