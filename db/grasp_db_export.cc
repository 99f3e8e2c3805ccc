// GraspDb::Export(): the whole database in one read transaction (a consistent snapshot while a
// writer appends), as one JSON document (robots, objects, runs, run_object_stats, grasps with
// contacts) or as CSV, one row per grasp (RFC 4180 quoting, doubles as the shortest round-trip-exact
// decimal, the 12 cluster extents as columns, joints as a JSON string); and ExportFormatFromName.
#include <charconv>
#include <map>
#include <optional>
#include <ostream>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::DumpJson;
using detail::Json;

namespace {

// Shortest decimal that parses back to the same double (round-trip exact).
std::string Shortest(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

Json PoseJson(const PoseRecord& p) {
  return Json{{"x", p.x}, {"y", p.y}, {"z", p.z}, {"qw", p.qw}, {"qx", p.qx}, {"qy", p.qy}, {"qz", p.qz}};
}

Json GraspJson(const GraspRecord& g) {
  Json contacts = Json::array();
  for (const auto& c : g.contacts) {
    contacts.push_back({{"hand", std::string(1, c.hand)},
                        {"link", c.link},
                        {"p", {c.p_OQ_O.x(), c.p_OQ_O.y(), c.p_OQ_O.z()}},
                        {"n", {c.n_O.x(), c.n_O.y(), c.n_O.z()}}});
  }
  Json j{{"id", g.id},
         {"run_id", g.run_id},
         {"object_id", g.object_id},
         {"attempt", g.attempt},
         {"left", PoseJson(g.X_OL)},
         {"right", PoseJson(g.X_OR)},
         {"coa", PoseJson(g.X_OC)},
         {"joints", g.joints},
         {"epsilon", g.epsilon},
         {"gws_volume", g.gws_volume},
         {"manip_left", g.manip_left},
         {"manip_right", g.manip_right},
         {"cluster_volume", g.cluster_volume},
         {"cluster_extents", g.cluster_extents},
         {"left_candidate", g.left_candidate ? Json(*g.left_candidate) : Json(nullptr)},
         {"right_candidate", g.right_candidate ? Json(*g.right_candidate) : Json(nullptr)},
         {"left_kind", CandidateKindName(g.left_kind)},
         {"right_kind", CandidateKindName(g.right_kind)},
         {"rest_pose", g.rest_pose ? Json(*g.rest_pose) : Json(nullptr)},
         {"contacts", contacts}};
  return j;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

Json RunJson(const RunRecord& r) {
  return Json{{"id", r.id},
              {"robot_id", r.robot_id},
              {"params", Json::parse(r.params_json, nullptr, false)},
              {"seed", r.seed},
              {"threads", r.threads},
              {"version", r.version},
              {"git_sha", r.git_sha},
              {"host", r.host},
              {"cpu", r.cpu},
              {"started_at", r.started_at},
              {"finished_at", r.finished_at ? Json(*r.finished_at) : Json(nullptr)},
              {"stats", r.stats_json ? Json::parse(*r.stats_json, nullptr, false) : Json(nullptr)}};
}

}  // namespace

ExportFormat ExportFormatFromName(const std::string& name) {
  if (name == "json") return ExportFormat::kJson;
  if (name == "csv") return ExportFormat::kCsv;
  Fail("export format '", name, "': unknown; expected json or csv");
}

void GraspDb::Export(ExportFormat format, std::ostream& out) const {
  Conn& c = impl_->c;
  // One read transaction: a consistent snapshot even while a writer is appending (unless the
  // caller already holds a transaction, which gives the same guarantee).
  const bool own_tx = sqlite3_get_autocommit(c.db) != 0;
  if (own_tx) c.Exec("BEGIN");
  try {
    std::map<int64_t, std::string> object_names;
    for (const auto& o : ListObjects()) object_names[o.id] = o.name;
    if (format == ExportFormat::kJson) {
      Json robots = Json::array(), objects = Json::array(), runs = Json::array(),
           stats = Json::array();
      for (const auto& r : ListRobots()) {
        robots.push_back({{"id", r.id},
                          {"name", r.name},
                          {"profile_sha256", r.profile_sha256},
                          {"urdf_sha256", r.urdf_sha256},
                          {"profile", Json::parse(r.profile_json, nullptr, false)},
                          {"created_at", r.created_at}});
      }
      for (const auto& o : ListObjects()) {
        objects.push_back({{"id", o.id},
                           {"name", o.name},
                           {"mesh_path", o.mesh_path},
                           {"mesh_sha256", o.mesh_sha256},
                           {"scale", o.scale},
                           {"com", {o.p_OM_O.x(), o.p_OM_O.y(), o.p_OM_O.z()}},
                           {"torque_scale", o.torque_scale},
                           {"status", ObjectStatusName(o.status)},
                           {"error", o.error},
                           {"updated_at", o.updated_at}});
      }
      for (const auto& r : ListRuns()) {
        runs.push_back(RunJson(r));
        for (const auto& t : ReadRunStats(r.id)) {
          stats.push_back({{"run_id", t.run_id},
                           {"object_id", t.object_id},
                           {"attempts", t.attempts},
                           {"valid_grasps", t.valid_grasps},
                           {"bimanual_candidates", t.bimanual_candidates},
                           {"bimanual_hypotheses", t.bimanual_hypotheses},
                           {"planning_time_s", t.planning_time_s},
                           {"cluster_count", t.cluster_count},
                           {"cluster_time_s", t.cluster_time_s},
                           {"wrench_count", t.wrench_count},
                           {"wrench_time_s", t.wrench_time_s},
                           {"collision_count", t.collision_count},
                           {"collision_time_s", t.collision_time_s},
                           {"extra", Json::parse(t.extra_json, nullptr, false)}});
        }
      }
      out << "{\"schema_version\":" << kGraspDbSchemaVersion << ",\n\"robots\":" << DumpJson(robots)
          << ",\n\"objects\":" << DumpJson(objects) << ",\n\"runs\":" << DumpJson(runs)
          << ",\n\"run_object_stats\":" << DumpJson(stats) << ",\n\"grasps\":[";
      bool first = true;
      ForEachGrasp({}, [&](const GraspRecord& g) {
        out << (first ? "\n" : ",\n") << DumpJson(GraspJson(g));
        first = false;
      });
      out << "\n]}\n";
    } else {
      out << "id,run_id,object_id,object,attempt";
      for (const char* p : {"left", "right", "coa"}) {
        for (const char* f : {"x", "y", "z", "qw", "qx", "qy", "qz"}) out << ',' << p << '_' << f;
      }
      out << ",epsilon,gws_volume,manip_left,manip_right,cluster_volume";
      for (const char* a : {"x", "y", "z", "roll", "pitch", "yaw"}) {
        out << ",cluster_lo_" << a << ",cluster_hi_" << a;
      }
      out << ",left_candidate,right_candidate,left_kind,right_kind,rest_pose,contacts,joints\n";
      auto opt = [](const std::optional<int64_t>& v) { return v ? std::to_string(*v) : std::string(); };
      ForEachGrasp({}, [&](const GraspRecord& g) {
        out << g.id << ',' << g.run_id << ',' << g.object_id << ',' << CsvField(object_names[g.object_id])
            << ',' << g.attempt;
        for (const PoseRecord* p : {&g.X_OL, &g.X_OR, &g.X_OC}) {
          for (double v : {p->x, p->y, p->z, p->qw, p->qx, p->qy, p->qz}) out << ',' << Shortest(v);
        }
        for (double v : {g.epsilon, g.gws_volume, g.manip_left, g.manip_right, g.cluster_volume}) {
          out << ',' << Shortest(v);
        }
        for (double v : g.cluster_extents) out << ',' << Shortest(v);
        out << ',' << opt(g.left_candidate) << ',' << opt(g.right_candidate) << ','
            << CandidateKindName(g.left_kind) << ',' << CandidateKindName(g.right_kind) << ','
            << opt(g.rest_pose) << ',' << g.contacts.size() << ',' << CsvField(DumpJson(Json(g.joints))) << '\n';
      });
    }
    if (own_tx) c.Exec("COMMIT");
  } catch (...) {
    if (own_tx) sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  if (!out) Fail("export grasp db '", c.path, "': write failed");
}

}  // namespace bigrasp::db
