#include "pipeline/wire.h"

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace bigrasp::pipeline::wire {
namespace {

using nlohmann::json;

json Pose7(const db::PoseRecord& p) { return json::array({p.x, p.y, p.z, p.qw, p.qx, p.qy, p.qz}); }
db::PoseRecord PoseOf(const json& j) {
  db::PoseRecord p;
  p.x = j.at(0); p.y = j.at(1); p.z = j.at(2);
  p.qw = j.at(3); p.qx = j.at(4); p.qy = j.at(5); p.qz = j.at(6);
  return p;
}
json V3(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
Vec3 V3Of(const json& j) { return Vec3(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()); }

json GraspJson(const db::GraspRecord& g) {
  json contacts = json::array();
  for (const auto& c : g.contacts)
    contacts.push_back({{"h", std::string(1, c.hand)}, {"l", c.link}, {"p", V3(c.p_OQ_O)}, {"n", V3(c.n_O)}});
  json j = {{"run", g.run_id},           {"obj", g.object_id},       {"a", g.attempt},
            {"L", Pose7(g.X_OL)},        {"R", Pose7(g.X_OR)},       {"C", Pose7(g.X_OC)},
            {"q", g.joints},             {"eps", g.epsilon},         {"vol", g.gws_volume},
            {"ml", g.manip_left},        {"mr", g.manip_right},      {"cv", g.cluster_volume},
            {"ce", g.cluster_extents},   {"c", contacts}};
  if (g.left_candidate) j["lc"] = *g.left_candidate;
  if (g.right_candidate) j["rc"] = *g.right_candidate;
  j["lk"] = db::CandidateKindName(g.left_kind);
  j["rk"] = db::CandidateKindName(g.right_kind);
  if (g.rest_pose) j["rp"] = *g.rest_pose;
  if (g.physics) {
    const db::PhysicsRecord& v = *g.physics;
    j["ph"] = {{"pr", v.protocol}, {"h", v.holds}, {"hs", v.holds_strict}, {"sm", v.slip_m}, {"sr", v.slip_rad},
               {"wd", v.worst_direction}, {"t", v.sim_s}, {"why", v.reason}, {"par", v.params_json}};
  }
  return j;
}

db::GraspRecord GraspOf(const json& j) {
  db::GraspRecord g;
  g.run_id = j.at("run");
  g.object_id = j.at("obj");
  g.attempt = j.at("a");
  g.X_OL = PoseOf(j.at("L"));
  g.X_OR = PoseOf(j.at("R"));
  g.X_OC = PoseOf(j.at("C"));
  g.joints = j.at("q").get<std::map<std::string, double>>();
  g.epsilon = j.at("eps");
  g.gws_volume = j.at("vol");
  g.manip_left = j.at("ml");
  g.manip_right = j.at("mr");
  g.cluster_volume = j.at("cv");
  g.cluster_extents = j.at("ce").get<std::array<double, db::kClusterExtents>>();
  if (j.contains("lc")) g.left_candidate = j["lc"].get<int64_t>();
  if (j.contains("rc")) g.right_candidate = j["rc"].get<int64_t>();
  g.left_kind = db::CandidateKindFromName(j.at("lk"));
  g.right_kind = db::CandidateKindFromName(j.at("rk"));
  if (j.contains("rp")) g.rest_pose = j["rp"].get<int64_t>();
  if (j.contains("ph")) {
    const json& p = j["ph"];
    db::PhysicsRecord v;
    v.protocol = p.at("pr");
    v.holds = p.at("h");
    v.holds_strict = p.at("hs");
    v.slip_m = p.at("sm");
    v.slip_rad = p.at("sr");
    v.worst_direction = p.at("wd");
    v.sim_s = p.at("t");
    v.reason = p.at("why");
    v.params_json = p.at("par");
    g.physics = v;
  }
  for (const auto& c : j.at("c")) {
    db::ContactRecord r;
    r.hand = c.at("h").get<std::string>().at(0);
    r.link = c.at("l");
    r.p_OQ_O = V3Of(c.at("p"));
    r.n_O = V3Of(c.at("n"));
    g.contacts.push_back(r);
  }
  return g;
}

json StatsJson(const db::RunObjectStats& s) {
  return {{"run", s.run_id},
          {"obj", s.object_id},
          {"attempts", s.attempts},
          {"valid", s.valid_grasps},
          {"cand", s.bimanual_candidates},
          {"hyp", s.bimanual_hypotheses},
          {"t", s.planning_time_s},
          {"cc", s.cluster_count},
          {"ct", s.cluster_time_s},
          {"wc", s.wrench_count},
          {"wt", s.wrench_time_s},
          {"kc", s.collision_count},
          {"kt", s.collision_time_s},
          {"extra", s.extra_json}};
}
db::RunObjectStats StatsOf(const json& j) {
  db::RunObjectStats s;
  s.run_id = j.at("run");
  s.object_id = j.at("obj");
  s.attempts = j.at("attempts");
  s.valid_grasps = j.at("valid");
  s.bimanual_candidates = j.at("cand");
  s.bimanual_hypotheses = j.at("hyp");
  s.planning_time_s = j.at("t");
  s.cluster_count = j.at("cc");
  s.cluster_time_s = j.at("ct");
  s.wrench_count = j.at("wc");
  s.wrench_time_s = j.at("wt");
  s.collision_count = j.at("kc");
  s.collision_time_s = j.at("kt");
  s.extra_json = j.at("extra");
  return s;
}

json ObjectJson(const db::ObjectRecord& o) {
  return {{"id", o.id},
          {"name", o.name},
          {"mesh_path", o.mesh_path},
          {"mesh_sha256", o.mesh_sha256},
          {"scale", o.scale},
          {"com", V3(o.p_OM_O)},
          {"torque_scale", o.torque_scale},
          {"status", db::ObjectStatusName(o.status)},
          {"error", o.error}};
}
db::ObjectRecord ObjectOf(const json& j) {
  db::ObjectRecord o;
  o.id = j.at("id");
  o.name = j.at("name");
  o.mesh_path = j.at("mesh_path");
  o.mesh_sha256 = j.at("mesh_sha256");
  o.scale = j.at("scale");
  o.p_OM_O = V3Of(j.at("com"));
  o.torque_scale = j.at("torque_scale");
  o.status = db::ObjectStatusFromName(j.at("status"));
  o.error = j.at("error");
  return o;
}

Bytes ToBytes(const json& j) { return json::to_cbor(j); }
template <typename F>
auto FromBytes(const Bytes& b, const char* what, F&& f) {
  try {
    return f(json::from_cbor(b));
  } catch (const json::exception& e) {
    Fail("mpi message '", what, "': cannot decode (", e.what(), ")");
  }
}

}  // namespace

Bytes EncodeGrasps(const std::vector<db::GraspRecord>& grasps) {
  json a = json::array();
  for (const auto& g : grasps) a.push_back(GraspJson(g));
  return ToBytes(a);
}
std::vector<db::GraspRecord> DecodeGrasps(const Bytes& bytes) {
  return FromBytes(bytes, "grasps", [](const json& a) {
    std::vector<db::GraspRecord> out;
    for (const auto& j : a) out.push_back(GraspOf(j));
    return out;
  });
}

Bytes EncodeStats(const db::RunObjectStats& s) { return ToBytes(StatsJson(s)); }
db::RunObjectStats DecodeStats(const Bytes& b) { return FromBytes(b, "checkpoint", StatsOf); }

Bytes EncodeBegin(const ObjectBegin& b) {
  json rest = json::array();
  for (const db::RestPoseRecord& r : b.rest_poses)
    rest.push_back({{"pose", r.pose}, {"p", r.probability}, {"X", Pose7(r.X_SO)}});
  return ToBytes({{"robot",
                   {{"name", b.robot.name},
                    {"profile_sha256", b.robot.profile_sha256},
                    {"urdf_sha256", b.robot.urdf_sha256},
                    {"profile_json", b.robot.profile_json}}},
                  {"object", ObjectJson(b.object)},
                  {"params", b.params_json},
                  {"seed", b.seed},
                  {"threads", b.threads},
                  {"rest", rest}});
}
ObjectBegin DecodeBegin(const Bytes& bytes) {
  return FromBytes(bytes, "begin", [](const json& j) {
    ObjectBegin b;
    const json& r = j.at("robot");
    b.robot.name = r.at("name");
    b.robot.profile_sha256 = r.at("profile_sha256");
    b.robot.urdf_sha256 = r.at("urdf_sha256");
    b.robot.profile_json = r.at("profile_json");
    b.object = ObjectOf(j.at("object"));
    b.params_json = j.at("params");
    b.seed = j.at("seed");
    b.threads = j.at("threads");
    if (j.contains("rest"))
      for (const json& e : j.at("rest")) {
        db::RestPoseRecord rec;
        rec.pose = e.at("pose");
        rec.probability = e.at("p");
        rec.X_SO = PoseOf(e.at("X"));
        b.rest_poses.push_back(rec);
      }
    return b;
  });
}

Bytes EncodeBeginReply(const BeginReply& r) {
  return ToBytes({{"ok", r.ok},
                  {"error", r.error},
                  {"run", r.state.run_id},
                  {"obj", r.state.object_id},
                  {"prev", StatsJson(r.state.prev)},
                  {"first", r.state.first_attempt},
                  {"streak", r.state.streak},
                  {"have", r.state.have},
                  {"rest_before", r.state.rest_grasps_before}});
}
BeginReply DecodeBeginReply(const Bytes& bytes) {
  return FromBytes(bytes, "begin reply", [](const json& j) {
    BeginReply r;
    r.ok = j.at("ok");
    r.error = j.at("error");
    r.state.run_id = j.at("run");
    r.state.object_id = j.at("obj");
    r.state.prev = StatsOf(j.at("prev"));
    r.state.first_attempt = j.at("first");
    r.state.streak = j.at("streak");
    r.state.have = j.at("have");
    r.state.rest_grasps_before = j.at("rest_before");
    return r;
  });
}

Bytes EncodeFinish(const ObjectFinish& f) {
  json j = {{"run", f.run_id}, {"obj", f.object_id}, {"status", db::ObjectStatusName(f.status)}, {"reason", f.reason}};
  if (f.stats) j["stats"] = StatsJson(*f.stats);
  return ToBytes(j);
}
ObjectFinish DecodeFinish(const Bytes& bytes) {
  return FromBytes(bytes, "finish", [](const json& j) {
    ObjectFinish f;
    f.run_id = j.at("run");
    f.object_id = j.at("obj");
    f.status = db::ObjectStatusFromName(j.at("status"));
    f.reason = j.at("reason");
    if (j.contains("stats")) f.stats = StatsOf(j["stats"]);
    return f;
  });
}

Bytes EncodeFailure(const Failure& f) { return ToBytes({{"object", ObjectJson(f.object)}, {"error", f.error}}); }
Failure DecodeFailure(const Bytes& bytes) {
  return FromBytes(bytes, "failure", [](const json& j) { return Failure{ObjectOf(j.at("object")), j.at("error")}; });
}

Bytes EncodeReport(const ObjectReport& r) {
  return ToBytes({{"name", r.name},
                  {"outcome", ObjectOutcomeName(r.outcome)},
                  {"reason", r.reason},
                  {"grasps", r.grasps},
                  {"seconds", r.seconds},
                  {"thread_seconds", r.thread_seconds}});
}
ObjectReport DecodeReport(const Bytes& bytes) {
  return FromBytes(bytes, "report", [](const json& j) {
    ObjectReport r;
    r.name = j.at("name");
    r.outcome = ObjectOutcomeFromName(j.at("outcome").get<std::string>());
    r.reason = j.at("reason");
    r.grasps = j.at("grasps");
    r.seconds = j.at("seconds");
    r.thread_seconds = j.at("thread_seconds");
    return r;
  });
}

}  // namespace bigrasp::pipeline::wire
