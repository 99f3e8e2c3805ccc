// Serial chains between any two links of a RobotModel, with fixed frames at both ends, plus
// allocation-free forward kinematics and geometric Jacobians on a per-thread workspace.
//
// A chain from link F (frame A = F * X_FA) to link T (frame B = T * X_TB) follows the tree path
// F -> ... -> common ancestor -> ... -> T. Joints passed while going UP the tree are traversed
// inversely (the ARMAR-III arms chain: left GCP -> left arm backwards -> Center of Arms -> right
// arm -> right GCP). The chain's variables are the actuated joints on the path, in path order
// (first = nearest to A). A mimic joint on the path follows its master if the master is a chain
// variable; otherwise it is frozen at multiplier * q_fixed[master] + offset (q_fixed = the robot
// configuration given to Between, default ZeroQ()).
//
// Threads: Chain and RobotModel are immutable after construction and may be shared by threads;
// each thread needs its own ChainWorkspace.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "kinematics/robot_model.h"

namespace bigrasp {

class ChainWorkspace;

class Chain {
 public:
  /// Chain from frame A (pose X_FA on link `from_link`) to frame B (pose X_TB on link `to_link`).
  /// `q_fixed` (size model.num_q(), or empty = model.ZeroQ()) gives the values of mimic masters
  /// that are not on the path. Throws Error naming a missing link. from_link == to_link is a valid
  /// 0-DoF chain. The chain keeps no reference to the model.
  static Chain Between(const RobotModel& model, const std::string& from_link, const Pose& X_FA,
                       const std::string& to_link, const Pose& X_TB, const VecX& q_fixed = VecX());

  /// Number of variables n.
  int dof() const { return static_cast<int>(q_indices_.size()); }
  /// For each chain variable i: its index into the robot's q.
  const std::vector<int>& q_indices() const { return q_indices_; }
  /// For each chain variable: the actuated joint's name.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Limits of the chain variables (size dof()).
  const VecX& lower() const { return lower_; }
  const VecX& upper() const { return upper_; }
  VecX MidQ() const { return 0.5 * (lower_ + upper_); }
  bool WithinLimits(const VecX& q_chain, double tol = 1e-9) const;

  const std::string& from_link() const { return from_link_; }
  const std::string& to_link() const { return to_link_; }
  const Pose& X_FA() const { return X_FA_; }
  const Pose& X_TB() const { return X_TB_; }
  /// Number of moving joints on the path (>= dof(); mimic joints count here).
  int num_moving_joints() const { return static_cast<int>(elements_.size()); }

  /// Writes the chain variables into a robot configuration (size model.num_q()); other entries are
  /// left unchanged.
  void ToRobotQ(const VecX& q_chain, VecX* q_robot) const;
  /// Reads the chain variables from a robot configuration. *q_chain is resized to dof().
  void FromRobotQ(const VecX& q_robot, VecX* q_chain) const;
  VecX FromRobotQ(const VecX& q_robot) const;

  /// One moving joint on the path: X_prev_pre (fixed) then Motion(axis, sign*(mult*q[var]+offset)).
  /// Public for kernels and tests; not needed by ordinary callers.
  struct Element {
    Pose X_fixed = Pose::Identity();  ///< Fixed transform from the previous element's frame.
    JointType type = JointType::kRevolute;
    Vec3 axis = Vec3::UnitX();  ///< Unit motion axis in the frame after X_fixed.
    int var = -1;               ///< Chain variable driving it; -1 = frozen (then `offset` is used).
    double scale = 1.0;         ///< sign * multiplier (sign = -1 when traversed upwards).
    double offset = 0.0;        ///< sign * offset (or the whole frozen value).
  };
  const std::vector<Element>& elements() const { return elements_; }
  /// Fixed transform after the last element to frame B.
  const Pose& X_last_B() const { return X_last_B_; }

 private:
  std::vector<int> q_indices_;
  std::vector<std::string> joint_names_;
  VecX lower_, upper_;
  std::string from_link_, to_link_;
  Pose X_FA_ = Pose::Identity(), X_TB_ = Pose::Identity();
  std::vector<Element> elements_;
  Pose X_last_B_ = Pose::Identity();
};

/// Per-thread scratch space for one chain (or any chain with at most the sizes given). Create one
/// per thread; ChainForward / ChainJacobian / SolveIk do not allocate when given one.
class ChainWorkspace {
 public:
  explicit ChainWorkspace(const Chain& chain);
  ChainWorkspace(int max_dof, int max_moving_joints);
  int max_dof() const { return max_dof_; }

  // Scratch used by the algorithms (public so kernels can reuse it; contents are unspecified).
  std::vector<Pose> X_A_pre;  ///< Frame of each element's motion (after X_fixed) in A.
  Mat6X J;                    ///< 6 x max_dof Jacobian scratch.
  Mat6X J_elem;               ///< 6 x max_moving_joints per-element columns.
  VecX q_a, q_b, dq, q_best;  ///< Size max_dof.
  MatX JJt;                   ///< 6 x 6.

 private:
  int max_dof_ = 0;
};

/// Pose X_AB of frame B in frame A at chain configuration q_chain (size chain.dof()).
Pose ChainForward(const Chain& chain, const VecX& q_chain, ChainWorkspace& ws);

/// Geometric Jacobian of frame B relative to frame A, expressed in A: 6 x dof, rows 0-2 the linear
/// velocity of B's origin, rows 3-5 the angular velocity of B, both in A, per unit joint rate
/// (rad/s or m/s). Mimic joints add their multiplier-scaled column to their master's column.
/// *J must be presized to 6 x chain.dof() for the call to be allocation-free (it is resized
/// otherwise). Also returns X_AB if X_AB is not null.
void ChainJacobian(const Chain& chain, const VecX& q_chain, ChainWorkspace& ws, Mat6X* J,
                   Pose* X_AB = nullptr);

}  // namespace bigrasp
