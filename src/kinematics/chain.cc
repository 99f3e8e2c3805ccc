#include "kinematics/chain.h"

#include <algorithm>

#include "core/error.h"

namespace bigrasp {

Chain Chain::Between(const RobotModel& model, const std::string& from_link, const Pose& X_FA,
                     const std::string& to_link, const Pose& X_TB, const VecX& q_fixed_in) {
  const int from = model.LinkIndex(from_link);
  const int to = model.LinkIndex(to_link);
  const VecX q_fixed = q_fixed_in.size() == model.num_q() ? q_fixed_in : model.ZeroQ();
  BIGRASP_CHECK(q_fixed_in.size() == 0 || q_fixed_in.size() == model.num_q(),
                "Chain::Between: q_fixed has size ", q_fixed_in.size());

  Chain chain;
  chain.from_link_ = from_link;
  chain.to_link_ = to_link;
  chain.X_FA_ = X_FA;
  chain.X_TB_ = X_TB;

  const std::vector<int> path = model.LinkPath(from, to);
  // Collect (joint, sign) along the path.
  struct Step {
    int joint;
    bool up;
  };
  std::vector<Step> steps;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const int a = path[i], b = path[i + 1];
    if (model.link(a).parent_link == b) {
      steps.push_back({model.link(a).parent_joint, true});
    } else {
      steps.push_back({model.link(b).parent_joint, false});
    }
  }
  // Variables: actuated joints on the path in path order.
  for (const Step& s : steps) {
    const Joint& j = model.joint(s.joint);
    if (j.actuated()) {
      chain.q_indices_.push_back(j.q_index);
      chain.joint_names_.push_back(j.name);
    }
  }
  const int n = static_cast<int>(chain.q_indices_.size());
  chain.lower_.resize(n);
  chain.upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    chain.lower_[i] = model.q_lower()[chain.q_indices_[i]];
    chain.upper_[i] = model.q_upper()[chain.q_indices_[i]];
  }
  auto var_of = [&](int q_index) {
    auto it = std::find(chain.q_indices_.begin(), chain.q_indices_.end(), q_index);
    return it == chain.q_indices_.end() ? -1 : static_cast<int>(it - chain.q_indices_.begin());
  };

  // One moving joint on the path; sign = -1 when it is traversed upwards (inverse motion).
  auto push_element = [&](const Joint& j, const Pose& X_fixed, double sign) {
    Element e;
    e.X_fixed = X_fixed;
    e.type = j.type;
    e.axis = j.axis_J;
    e.var = var_of(j.q_index);
    if (e.var >= 0) {
      e.scale = sign * j.multiplier;
      e.offset = sign * j.offset;
    } else {  // a mimic whose master is not a chain variable: frozen
      e.scale = 0.0;
      e.offset = sign * (j.multiplier * q_fixed[j.q_index] + j.offset);
    }
    chain.elements_.push_back(e);
  };

  Pose T = X_FA.inverse();  // accumulated fixed transform since the last element
  for (const Step& s : steps) {
    const Joint& j = model.joint(s.joint);
    if (s.up) {
      if (j.moves()) {
        push_element(j, T, -1.0);
        T = j.X_PJ.inverse();
      } else {
        T = T * j.X_PJ.inverse();
      }
    } else {
      T = T * j.X_PJ;
      if (j.moves()) {
        push_element(j, T, 1.0);
        T = Pose::Identity();
      }
    }
  }
  chain.X_last_B_ = T * X_TB;
  return chain;
}

bool Chain::WithinLimits(const VecX& q, double tol) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!(q[i] >= lower_[i] - tol && q[i] <= upper_[i] + tol)) return false;
  }
  return true;
}

void Chain::ToRobotQ(const VecX& q_chain, VecX* q_robot) const {
  BIGRASP_CHECK(q_chain.size() == dof(), "Chain::ToRobotQ: q_chain has size ", q_chain.size());
  for (int i = 0; i < dof(); ++i) {
    BIGRASP_CHECK(q_indices_[i] < q_robot->size(), "Chain::ToRobotQ: robot q too small");
    (*q_robot)[q_indices_[i]] = q_chain[i];
  }
}

void Chain::FromRobotQ(const VecX& q_robot, VecX* q_chain) const {
  if (q_chain->size() != dof()) q_chain->resize(dof());
  for (int i = 0; i < dof(); ++i) {
    BIGRASP_CHECK(q_indices_[i] < q_robot.size(), "Chain::FromRobotQ: robot q too small");
    (*q_chain)[i] = q_robot[q_indices_[i]];
  }
}

VecX Chain::FromRobotQ(const VecX& q_robot) const {
  VecX q;
  FromRobotQ(q_robot, &q);
  return q;
}

ChainWorkspace::ChainWorkspace(const Chain& chain)
    : ChainWorkspace(chain.dof(), chain.num_moving_joints()) {}

ChainWorkspace::ChainWorkspace(int max_dof, int max_moving_joints) : max_dof_(max_dof) {
  X_A_pre.assign(std::max(1, max_moving_joints), Pose::Identity());
  J.setZero(6, max_dof);
  J_elem.setZero(6, std::max(1, max_moving_joints));
  q_a.setZero(max_dof);
  q_b.setZero(max_dof);
  dq.setZero(max_dof);
  q_best.setZero(max_dof);
  JJt.setZero(6, 6);
}

namespace {

// X * Motion(type, axis, value) without building the motion as a general transform.
inline void ApplyMotion(JointType type, const Vec3& axis, double value, Pose* X) {
  if (type == JointType::kPrismatic) {
    X->translation() += X->linear() * (axis * value);
  } else {
    X->linear() = X->linear() * Eigen::AngleAxisd(value, axis).toRotationMatrix();
  }
}

inline double ElementValue(const Chain::Element& e, const VecX& q) {
  return e.var >= 0 ? e.scale * q[e.var] + e.offset : e.offset;
}

}  // namespace

Pose ChainForward(const Chain& chain, const VecX& q_chain, ChainWorkspace& ws) {
  BIGRASP_CHECK(q_chain.size() == chain.dof(), "ChainForward: q has size ", q_chain.size(),
                ", chain has ", chain.dof(), " DoF");
  Pose X = Pose::Identity();
  const auto& elements = chain.elements();
  for (size_t i = 0; i < elements.size(); ++i) {
    const auto& e = elements[i];
    X = X * e.X_fixed;
    ApplyMotion(e.type, e.axis, ElementValue(e, q_chain), &X);
  }
  return X * chain.X_last_B();
}

void ChainJacobian(const Chain& chain, const VecX& q_chain, ChainWorkspace& ws, Mat6X* J,
                   Pose* X_AB_out) {
  BIGRASP_CHECK(q_chain.size() == chain.dof(), "ChainJacobian: q has size ", q_chain.size(),
                ", chain has ", chain.dof(), " DoF");
  const auto& elements = chain.elements();
  BIGRASP_CHECK(ws.X_A_pre.size() >= elements.size(), "ChainJacobian: workspace too small");
  if (J->rows() != 6 || J->cols() != chain.dof()) J->resize(6, chain.dof());
  Pose X = Pose::Identity();
  for (size_t i = 0; i < elements.size(); ++i) {
    const auto& e = elements[i];
    X = X * e.X_fixed;
    ws.X_A_pre[i] = X;
    ApplyMotion(e.type, e.axis, ElementValue(e, q_chain), &X);
  }
  const Pose X_AB = X * chain.X_last_B();
  const Vec3 p_AB = X_AB.translation();
  J->setZero();
  for (size_t i = 0; i < elements.size(); ++i) {
    const auto& e = elements[i];
    if (e.var < 0) continue;
    const Vec3 w = ws.X_A_pre[i].linear() * e.axis;
    if (e.type == JointType::kPrismatic) {
      J->col(e.var).head<3>() += e.scale * w;
    } else {
      J->col(e.var).head<3>() += e.scale * w.cross(p_AB - ws.X_A_pre[i].translation());
      J->col(e.var).tail<3>() += e.scale * w;
    }
  }
  if (X_AB_out) *X_AB_out = X_AB;
}

}  // namespace bigrasp
