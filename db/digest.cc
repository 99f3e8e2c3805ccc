#include "db/digest.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>
#include <tuple>

#include "core/error.h"
#include "core/hash.h"

namespace bigrasp::db {

namespace {

// Appends fields to a byte string so that different field sequences never give the same bytes:
// strings are length-prefixed, every field ends with ';', doubles are their bit patterns (so -0.0
// and 0.0, or two values one ulp apart, differ; decimal printing could hide that).
class Canon {
 public:
  Canon& Tag(const char* t) {
    out_ += t;
    out_ += '=';
    return *this;
  }
  Canon& Str(std::string_view s) {
    out_ += std::to_string(s.size());
    out_ += ':';
    out_.append(s.data(), s.size());
    out_ += ';';
    return *this;
  }
  Canon& Int(int64_t v) {
    out_ += std::to_string(v);
    out_ += ';';
    return *this;
  }
  Canon& OptInt(const std::optional<int64_t>& v) {
    if (!v) {
      out_ += "null;";
      return *this;
    }
    return Int(*v);
  }
  Canon& Dbl(double v) {
    uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    char buf[24];
    std::snprintf(buf, sizeof(buf), "%016" PRIx64 ";", bits);
    out_ += buf;
    return *this;
  }
  Canon& Pose(const PoseRecord& p) {
    for (double v : {p.x, p.y, p.z, p.qw, p.qx, p.qy, p.qz}) Dbl(v);
    return *this;
  }
  Canon& Raw(const std::string& bytes) {
    out_ += bytes;
    return *this;
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

}  // namespace

std::string CanonicalParams(const std::string& params_json) {
  const nlohmann::json j = nlohmann::json::parse(params_json, nullptr, false);
  if (j.is_discarded()) Fail("run parameters are not JSON: ", params_json.substr(0, 80));
  // nlohmann::json keeps object keys sorted (std::map), so dump() is canonical.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

bool SameParams(const std::string& params_a, const std::string& params_b) {
  return params_a == params_b || CanonicalParams(params_a) == CanonicalParams(params_b);
}

std::string ParamsSha256(const std::string& params_json) { return Sha256Hex(CanonicalParams(params_json)); }

std::string RunIdentity(const RobotRecord& robot, const RunRecord& run) {
  Canon c;
  c.Tag("robot").Str(robot.name).Str(robot.profile_sha256).Str(robot.urdf_sha256);
  c.Tag("seed").Int(static_cast<int64_t>(run.seed));
  c.Tag("params").Str(CanonicalParams(run.params_json));
  return Sha256Hex(c.str());
}

std::string GraspContent(const GraspRecord& g) {
  Canon c;
  c.Tag("attempt").Int(g.attempt);
  c.Tag("left").Pose(g.X_OL).Tag("right").Pose(g.X_OR).Tag("coa").Pose(g.X_OC);
  c.Tag("joints").Int(static_cast<int64_t>(g.joints.size()));
  for (const auto& [name, v] : g.joints) c.Str(name).Dbl(v);  // std::map: sorted by name
  c.Tag("epsilon").Dbl(g.epsilon).Tag("gws_volume").Dbl(g.gws_volume);
  c.Tag("manip").Dbl(g.manip_left).Dbl(g.manip_right);
  c.Tag("cluster").Dbl(g.cluster_volume);
  for (double v : g.cluster_extents) c.Dbl(v);
  c.Tag("candidates").OptInt(g.left_candidate).OptInt(g.right_candidate);
  c.Tag("kinds").Str(CandidateKindName(g.left_kind)).Str(CandidateKindName(g.right_kind));
  c.Tag("rest_pose").OptInt(g.rest_pose);
  c.Tag("contacts").Int(static_cast<int64_t>(g.contacts.size()));
  for (const ContactRecord& ct : g.contacts) {
    c.Str(std::string_view(&ct.hand, 1)).Str(ct.link);
    for (double v : {ct.p_OQ_O.x(), ct.p_OQ_O.y(), ct.p_OQ_O.z(), ct.n_O.x(), ct.n_O.y(), ct.n_O.z()}) c.Dbl(v);
  }
  return c.str();
}

std::vector<ObjectDigest> ContentDigest(const GraspDb& db, bool counters, bool mesh_file) {
  std::map<int64_t, RobotRecord> robots;
  for (RobotRecord& r : db.ListRobots()) robots[r.id] = std::move(r);
  std::map<int64_t, std::string> identity;  // run id -> RunIdentity
  // object id -> (run identity, counters) of its run_object_stats rows
  std::map<int64_t, std::vector<std::pair<std::string, std::string>>> stats;
  for (const RunRecord& r : db.ListRuns()) {
    const auto robot = robots.find(r.robot_id);
    if (robot == robots.end()) Fail("digest grasp db '", db.path(), "': run ", r.id, " refers to a missing robot");
    identity[r.id] = RunIdentity(robot->second, r);
    if (!counters) continue;
    for (const RunObjectStats& t : db.ReadRunStats(r.id)) {
      Canon c;
      c.Tag("counters").Int(t.attempts).Int(t.valid_grasps).Int(t.bimanual_candidates);
      c.Int(t.bimanual_hypotheses).Int(t.cluster_count).Int(t.wrench_count).Int(t.collision_count);
      stats[t.object_id].emplace_back(identity[r.id], c.str());
    }
  }

  std::vector<ObjectDigest> out;
  for (const ObjectRecord& o : db.ListObjects()) {
    Canon c;
    c.Tag("object").Str(o.name).Str(mesh_file ? o.mesh_sha256 : std::string()).Dbl(o.scale);
    c.Dbl(o.p_OM_O.x()).Dbl(o.p_OM_O.y()).Dbl(o.p_OM_O.z()).Dbl(o.torque_scale);
    c.Str(ObjectStatusName(o.status)).Str(o.error);
    for (const RestPoseRecord& r : db.ReadRestPoses(o.id)) {
      c.Tag("rest_pose").Int(r.pose).Dbl(r.probability).Pose(r.X_SO);
    }
    if (counters) {
      auto& rows = stats[o.id];
      std::sort(rows.begin(), rows.end());
      for (const auto& [run, text] : rows) c.Tag("run").Str(run).Raw(text);
    }
    // (run identity, attempt, content): the content breaks ties of two run rows with one identity.
    std::vector<std::tuple<std::string, int64_t, std::string>> grasps;
    // Physics verdicts (schema 5) join their grasp's content; a grasp without any adds nothing, so
    // the digest of a database never validated is what it was before verdicts existed.
    std::map<int64_t, std::string> physics;
    for (const PhysicsRecord& p : db.ReadPhysics(o.id)) {
      Canon pc;
      pc.Tag("physics").Str(p.protocol).Int(p.holds ? 1 : 0).Int(p.holds_strict ? 1 : 0).Dbl(p.slip_m).Dbl(p.slip_rad);
      pc.Str(p.worst_direction).Dbl(p.sim_s).Str(p.reason).Str(CanonicalParams(p.params_json));
      physics[p.grasp_id] += pc.str();
    }
    GraspFilter of_object;
    of_object.object_id = o.id;
    db.ForEachGrasp(of_object, [&](const GraspRecord& g) {
      const auto run = identity.find(g.run_id);
      if (run == identity.end())
        Fail("digest grasp db '", db.path(), "': grasp ", g.id, " refers to a missing run ", g.run_id);
      const auto ph = physics.find(g.id);
      grasps.emplace_back(run->second, g.attempt, ph == physics.end() ? GraspContent(g) : GraspContent(g) + ph->second);
    });
    std::sort(grasps.begin(), grasps.end());
    for (const auto& [run, attempt, content] : grasps) c.Tag("grasp").Str(run).Raw(content);
    out.push_back(ObjectDigest{o.name, ObjectStatusName(o.status), static_cast<int64_t>(grasps.size()),
                               Sha256Hex(c.str())});
  }
  std::sort(out.begin(), out.end(), [](const ObjectDigest& a, const ObjectDigest& b) { return a.name < b.name; });
  return out;
}

std::string FormatDigest(const std::vector<ObjectDigest>& digest) {
  std::string lines;
  int64_t grasps = 0;
  for (const ObjectDigest& d : digest) {
    lines += d.name + " " + d.status + " " + std::to_string(d.grasps) + " " + d.sha256 + "\n";
    grasps += d.grasps;
  }
  return lines + "total " + std::to_string(digest.size()) + " " + std::to_string(grasps) + " " + Sha256Hex(lines) +
         "\n";
}

}  // namespace bigrasp::db
