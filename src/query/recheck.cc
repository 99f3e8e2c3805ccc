#include "query/recheck.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "collision/collision.h"
#include "core/error.h"
#include "core/pose.h"
#include "core/strings.h"
#include "grasp/hand_model.h"
#include "grasp/wrench_space.h"
#include "collision/robot_collision.h"

namespace bigrasp {
namespace {


}  // namespace

RecheckOptions RecheckOptions::FromRunParams(const std::string& params_json) {
  const nlohmann::json j = nlohmann::json::parse(params_json, nullptr, false);
  if (!j.is_object()) Fail("re-check: run parameters are not a JSON object");
  RecheckOptions o;
  // Runs since planner revision 1 keep them under "wrench" (pipeline/run_spec.cc); older runs at the top.
  const nlohmann::json& w = j.contains("wrench") && j["wrench"].is_object() ? j["wrench"] : j;
  if (w.contains("mu") && w["mu"].is_number()) o.mu = w["mu"].get<double>();
  if (w.contains("cone_edges") && w["cone_edges"].is_number_integer()) o.cone_edges = w["cone_edges"].get<int>();
  if (j.contains("ik") && j["ik"].is_object()) {
    const auto& ik = j["ik"];
    if (ik.contains("tol_position") && ik["tol_position"].is_number())
      o.tol_position = 1.5 * ik["tol_position"].get<double>();
    if (ik.contains("tol_rotation") && ik["tol_rotation"].is_number())
      o.tol_rotation = 1.5 * ik["tol_rotation"].get<double>();
  }
  o.mesh_repair = MeshRepairFromRunParams(params_json);
  return o;
}

MeshRepairOptions MeshRepairFromRunParams(const std::string& params_json) {
  const nlohmann::json j = nlohmann::json::parse(params_json, nullptr, false);
  if (!j.is_object()) Fail("re-check: run parameters are not a JSON object");
  MeshRepairOptions o;
  if (!j.contains("mesh_repair") || !j["mesh_repair"].is_object()) {
    o.orient = false;  // planned before the repair existed: the mesh as loaded
    o.max_hole_area_fraction = 0.0;
    return o;
  }
  const nlohmann::json& m = j["mesh_repair"];
  if (m.contains("orient") && m["orient"].is_boolean()) o.orient = m["orient"].get<bool>();
  if (m.contains("max_hole_area_fraction") && m["max_hole_area_fraction"].is_number())
    o.max_hole_area_fraction = m["max_hole_area_fraction"].get<double>();
  if (m.contains("max_hole_edges") && m["max_hole_edges"].is_number_integer())
    o.max_hole_edges = m["max_hole_edges"].get<int>();
  return o;
}

struct GraspRecheck::Impl {
  const RobotProfile& profile;
  db::ObjectRecord object;
  RecheckOptions options;
  CollisionGeometry object_geometry;
  CollisionGeometry point;  // a 1 um sphere: point-to-surface distances through FCL
  std::vector<std::unique_ptr<CollisionGeometry>> link_geometry;  // per robot link (null: none)
  std::unique_ptr<RobotCollisionModel> robot;  // hands in their own group (held against the object)
  std::set<std::string> finger_joints;  // profile finger joints, both hands

  Impl(const RobotProfile& p, const TriangleMesh& object_O, const db::ObjectRecord& obj, const RecheckOptions& o)
      : profile(p), object(obj), options(o), object_geometry(CollisionGeometry::FromMesh(object_O)),
        point(CollisionGeometry::Sphere(1e-6)) {
    const RobotModel& model = p.model();
    link_geometry.resize(model.num_links());
    for (int k = 0; k < model.num_links(); ++k) {
      if (model.link(k).collision.empty()) continue;
      const TriangleMesh m = LinkCollisionMesh(model.link(k));
      if (m.NumTriangles() > 0) link_geometry[k] = std::make_unique<CollisionGeometry>(CollisionGeometry::FromMesh(m));
    }
    if (o.collisions)
      robot = std::make_unique<RobotCollisionModel>(RobotCollisionModel::FromProfile(p, &object_geometry, true));
    for (Side s : {Side::kLeft, Side::kRight})
      for (const FingerSpec& f : p.hand(s).fingers) finger_joints.insert(f.joints.begin(), f.joints.end());
  }

  double PointDistance(const Vec3& p, const CollisionGeometry& g, const Pose& X) const {
    Pose X_p = Pose::Identity();
    X_p.translation() = p;
    return Distance(point, X_p, g, X) + 1e-6;
  }
};

GraspRecheck::GraspRecheck(const RobotProfile& profile, const TriangleMesh& object_O,
                           const db::ObjectRecord& object, const RecheckOptions& options)
    : impl_(std::make_unique<Impl>(profile, object_O, object, options)) {}
GraspRecheck::~GraspRecheck() = default;
GraspRecheck::GraspRecheck(GraspRecheck&&) noexcept = default;

std::vector<std::string> GraspRecheck::Check(const db::GraspRecord& g) const {
  const Impl& m = *impl_;
  const RobotProfile& profile = m.profile;
  const RobotModel& model = profile.model();
  const RecheckOptions& o = m.options;
  std::vector<std::string> problems;
  auto problem = [&](auto&&... parts) { problems.push_back(StrCat<4>(parts...)); };

  // Joints: names, limits, mimic values as overrides.
  VecX q = profile.OpenHandsQ();
  JointOverrides overrides;
  std::vector<std::string> unknown;
  model.SplitJointValues(g.joints, &q, &overrides, &unknown);
  for (const std::string& n : unknown) problem("stored joint '", n, "' is not a moving joint of the robot");
  for (const std::string& n : m.finger_joints)
    if (!g.joints.count(n)) problem("finger joint '", n, "' is not stored");
  for (const auto& [name, value] : g.joints) {
    const int j = model.FindJoint(name);
    if (j < 0 || !model.joint(j).moves()) continue;
    const Joint& jt = model.joint(j);
    if (!std::isfinite(value)) {
      problem("joint '", name, "' is not finite");
      continue;
    }
    if (jt.type == JointType::kContinuous) continue;
    bool check = !jt.is_mimic;
    if (jt.is_mimic) {  // a mimic joint whose formula already leaves its limits at the open hand
      const double at_open = model.JointValue(j, profile.OpenHandsQ());
      check = at_open >= jt.lower - 1e-9 && at_open <= jt.upper + 1e-9;
    }
    if (check && (value < jt.lower - 1e-9 || value > jt.upper + 1e-9))
      problem("joint '", name, "' = ", value, " outside its limits [", jt.lower, ", ", jt.upper, "]");
  }

  // Tree FK of the stored joints against the stored frames.
  const std::vector<Pose> X_BK = model.ForwardKinematics(q, overrides);
  const Pose X_BR = profile.X_BG(Side::kRight, X_BK);
  const Pose X_OL = g.X_OL.ToPose(), X_OR = g.X_OR.ToPose(), X_OC = g.X_OC.ToPose();
  const Pose X_OB = profile.BaseInObject(X_OL, X_BK);
  const Pose X_OR_fk = X_OB * X_BR;
  if (TranslationDistance(X_OR_fk, X_OR) > o.tol_position || RotationAngle(X_OR_fk, X_OR) > o.tol_rotation)
    problem("FK of the stored joints puts the right grasp frame ", 1e3 * TranslationDistance(X_OR_fk, X_OR),
            " mm / ", RotationAngle(X_OR_fk, X_OR), " rad from the stored X_OR");
  const Pose X_OC_fk = X_OB * X_BK[model.LinkIndex(profile.center_of_arms_link())];
  if (TranslationDistance(X_OC_fk, X_OC) > o.tol_position || RotationAngle(X_OC_fk, X_OC) > o.tol_rotation)
    problem("FK of the stored joints puts the Center of Arms ", 1e3 * TranslationDistance(X_OC_fk, X_OC),
            " mm from the stored X_OC");

  // Contacts: on the object, on their link as FK poses it; both hands.
  int per_hand[2] = {0, 0};
  std::vector<Contact> contacts;
  for (size_t i = 0; i < g.contacts.size(); ++i) {
    const db::ContactRecord& c = g.contacts[i];
    if (c.hand != 'L' && c.hand != 'R') {
      problem("contact ", i, ": hand '", c.hand, "'");
      continue;
    }
    ++per_hand[c.hand == 'L' ? 0 : 1];
    if (std::abs(c.n_O.norm() - 1.0) > 1e-6) problem("contact ", i, ": normal is not a unit vector");
    const double d_object = m.PointDistance(c.p_OQ_O, m.object_geometry, Pose::Identity());
    if (d_object > o.contact_on_object)
      problem("contact ", i, " (", c.link, "): ", 1e3 * d_object, " mm from the object surface");
    const int k = model.FindLink(c.link);
    if (k < 0) {
      problem("contact ", i, ": link '", c.link, "' is not a link of the robot");
    } else if (!m.link_geometry[k]) {
      problem("contact ", i, ": link '", c.link, "' has no collision geometry");
    } else {
      const double d_link = m.PointDistance(c.p_OQ_O, *m.link_geometry[k], X_OB * X_BK[k]);
      if (d_link > o.contact_on_link)
        problem("contact ", i, " (", c.link, "): ", 1e3 * d_link,
                " mm from its link posed by FK of the stored joints");
    }
    Contact ct;
    ct.p_O = c.p_OQ_O;
    ct.n_O = c.n_O;
    ct.hand = c.hand == 'L' ? 0 : 1;
    ct.link = k;
    contacts.push_back(ct);
  }
  if (per_hand[0] == 0 || per_hand[1] == 0)
    problem("contacts on one hand only (left ", per_hand[0], ", right ", per_hand[1], ")");

  // Epsilon, recomputed with the full qhull hull about the stored centre of mass.
  if (!contacts.empty()) {
    WrenchSpaceOptions wo;
    wo.mu = o.mu;
    wo.cone_edges = o.cone_edges;
    wo.method = WrenchMethod::kQhull;
    wo.compute_volume = false;
    WrenchSpaceWorkspace ws;
    const WrenchSpaceResult w = EvaluateGraspWrenchSpace(contacts, m.object.p_OM_O, m.object.torque_scale, wo, &ws);
    if (!w.force_closure) problem("the stored contacts are not in force closure (qhull)");
    if (std::abs(w.epsilon - g.epsilon) > o.epsilon_tol)
      problem("epsilon recomputed ", w.epsilon, ", stored ", g.epsilon);
  }

  // Collisions (world frame = O), with the colliding pairs named.
  if (m.robot) {
    RobotCollisionState st(*m.robot);
    const int object_body = m.robot->object_body();
    auto name = [&](int body) { return body == object_body ? std::string("object") : model.link(body).name; };
    auto list = [&](const std::vector<CollisionPair>& pairs) {
      std::set<std::pair<std::string, std::string>> names;
      for (const CollisionPair& c : pairs) names.insert(std::minmax(name(c.body_a), name(c.body_b)));
      std::string out;
      for (const auto& [a, b] : names) out += (out.empty() ? "" : ", ") + a + " / " + b;
      return out;
    };
    VecX q_open = q;
    for (Side s : {Side::kLeft, Side::kRight}) profile.SetHandClosure(s, 0.0, &q_open);
    st.SetConfiguration(q_open, X_OB);
    st.SetObjectPose(Pose::Identity());
    std::vector<CollisionPair> hits = st.SelfCollisionPairs();
    CollisionPair c;
    if (st.RobotObjectCollision(&c)) hits.push_back(c);
    if (!hits.empty()) problem("with open hands at the stored arm joints the robot collides: ", list(hits));
    st.SetConfiguration(q, overrides, X_OB);
    st.SetObjectPose(Pose::Identity());
    hits = st.SelfCollisionPairs(/*within_hands=*/false);  // fingers close independently
    if (st.BodyObjectCollision(&c)) hits.push_back(c);
    if (!hits.empty()) problem("with the stored closed hands the robot collides (body vs object, self): ", list(hits));
  }
  return problems;
}

}  // namespace bigrasp
