#include "pipeline/convert.h"

#include <set>

#include "core/error.h"

namespace bigrasp::pipeline {

db::GraspRecord ToRecord(const BimanualGrasp& g, const RobotProfile& profile, const Chain& arms,
                         int64_t run_id, int64_t object_id) {
  db::GraspRecord r;
  r.run_id = run_id;
  r.object_id = object_id;
  r.attempt = static_cast<int64_t>(g.attempt);
  r.X_OL = db::PoseRecord::FromPose(g.X_OL);
  r.X_OR = db::PoseRecord::FromPose(g.X_OR);
  r.X_OC = db::PoseRecord::FromPose(g.X_OC);
  const RobotModel& model = profile.model();
  for (int i = 0; i < arms.dof(); ++i) r.joints[arms.joint_names()[i]] = g.q_robot[arms.q_indices()[i]];
  // Fingers: every hand joint as closed (mimic joints included), and any profile finger joint
  // that moves no hand link.
  for (Side s : {Side::kLeft, Side::kRight})
    for (const FingerSpec& f : profile.hand(s).fingers)
      for (size_t k = 0; k < f.joints.size(); ++k) r.joints[f.joints[k]] = g.q_robot[f.q_indices[k]];
  for (const auto& [name, value] : g.hand_joints) r.joints[name] = value;
  r.epsilon = g.wrench.epsilon;
  r.gws_volume = g.wrench.volume;
  r.manip_left = g.manip.left;
  r.manip_right = g.manip.right;
  r.cluster_volume = g.cluster.volume;
  for (int k = 0; k < db::kClusterExtents; ++k) {
    // Stored as offsets: lower bounds negative.
    r.cluster_extents[k] = (k % 2 == 0) ? -g.cluster.extents[k] : g.cluster.extents[k];
  }
  r.left_candidate = g.candidate_left;
  r.right_candidate = g.candidate_right;
  r.left_kind = g.palm_left ? db::CandidateKind::kPalm : db::CandidateKind::kMedial;
  r.right_kind = g.palm_right ? db::CandidateKind::kPalm : db::CandidateKind::kMedial;
  for (const Contact& c : g.contacts) {
    db::ContactRecord cr;
    cr.hand = c.hand == 0 ? 'L' : 'R';
    cr.link = c.link >= 0 ? model.link(c.link).name : "";
    cr.p_OQ_O = c.p_O;
    cr.n_O = c.n_O;
    r.contacts.push_back(cr);
  }
  return r;
}

BimanualGrasp FromRecord(const db::GraspRecord& r, const RobotProfile& profile, const Chain& arms) {
  const RobotModel& model = profile.model();
  BimanualGrasp g;
  g.attempt = static_cast<uint64_t>(r.attempt);
  g.candidate_left = r.left_candidate.value_or(-1);
  g.candidate_right = r.right_candidate.value_or(-1);
  g.palm_left = r.left_kind == db::CandidateKind::kPalm;
  g.palm_right = r.right_kind == db::CandidateKind::kPalm;
  g.X_OL = r.X_OL.ToPose();
  g.X_OR = r.X_OR.ToPose();
  g.X_OC = r.X_OC.ToPose();
  std::vector<std::string> unknown;
  g.q_robot = VecX::Zero(model.num_q());
  model.SplitJointValues(r.joints, &g.q_robot, &g.joint_overrides, &unknown);
  if (!unknown.empty())
    Fail("grasp record (attempt ", r.attempt, "): joint '", unknown.front(), "' is not a joint of robot '",
         profile.name(), "'");
  // hand_joints: every stored joint that is not an arms-chain joint (the closed hands' joints,
  // mimic ones included, as ToRecord wrote them), by name.
  std::set<std::string> arm_joints(arms.joint_names().begin(), arms.joint_names().end());
  for (const auto& [name, value] : r.joints)
    if (!arm_joints.count(name)) g.hand_joints.emplace_back(name, value);
  g.wrench.epsilon = r.epsilon;
  g.wrench.force_closure = r.epsilon > 0;
  g.wrench.volume = r.gws_volume;
  g.manip.left = r.manip_left;
  g.manip.right = r.manip_right;
  g.manip_before = g.manip;
  g.cluster.volume = r.cluster_volume;
  for (int k = 0; k < db::kClusterExtents; ++k)
    g.cluster.extents[k] = (k % 2 == 0) ? -r.cluster_extents[k] : r.cluster_extents[k];
  for (const db::ContactRecord& cr : r.contacts) {
    Contact c;
    c.hand = cr.hand == 'L' ? 0 : 1;
    c.link = -1;
    if (!cr.link.empty()) {
      c.link = model.FindLink(cr.link);
      if (c.link < 0)
        Fail("grasp record (attempt ", r.attempt, "): contact link '", cr.link, "' is not a link of robot '",
             profile.name(), "'");
    }
    c.p_O = cr.p_OQ_O;
    c.n_O = cr.n_O;
    g.contacts.push_back(c);
  }
  return g;
}

}  // namespace bigrasp::pipeline
