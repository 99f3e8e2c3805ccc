// GraspDb's catalog: the rows around the grasps. Robots (upsert by name and hashes), objects (upsert
// by name, guarded against a changed mesh under stored grasps; status and error), runs (BeginRun
// fills the provenance fields from core/version.h; FinishRun; SetRunSpan for merged runs), the
// per-(run, object) Table I counters, and the objects' resting poses.
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/version.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::BindPose;
using detail::Conn;
using detail::OpScope;
using detail::ReadPose;
using detail::Stmt;
using detail::UnitLength;

namespace {

ObjectRecord ReadObjectRow(const Stmt& s) {
  ObjectRecord o;
  o.id = s.Int(0);
  o.name = s.Text(1);
  o.mesh_path = s.Text(2);
  o.mesh_sha256 = s.Text(3);
  o.scale = s.Double(4);
  o.p_OM_O = Vec3(s.Double(5), s.Double(6), s.Double(7));
  o.torque_scale = s.Double(8);
  o.status = ObjectStatusFromName(s.Text(9));
  o.error = s.Text(10);
  o.updated_at = s.Text(11);
  return o;
}
constexpr const char* kObjectColumns =
    "id, name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, torque_scale, status, error, "
    "updated_at";

RunRecord ReadRunRow(const Stmt& s) {
  RunRecord r;
  r.id = s.Int(0);
  r.robot_id = s.Int(1);
  r.params_json = s.Text(2);
  r.seed = static_cast<uint64_t>(s.Int(3));
  r.threads = static_cast<int>(s.Int(4));
  r.version = s.Text(5);
  r.git_sha = s.Text(6);
  r.host = s.Text(7);
  r.cpu = s.Text(8);
  r.started_at = s.Text(9);
  r.finished_at = s.OptText(10);
  r.stats_json = s.OptText(11);
  return r;
}
constexpr const char* kRunColumns =
    "id, robot_id, params, seed, threads, version, git_sha, host, cpu, started_at, finished_at, stats";

constexpr const char* kStatsColumns =
    "run_id, object_id, attempts, valid_grasps, bimanual_candidates, bimanual_hypotheses, "
    "planning_time_s, cluster_count, cluster_time_s, wrench_count, wrench_time_s, collision_count, "
    "collision_time_s, extra";

}  // namespace

// ---- robots, objects, runs ----------------------------------------------------------------------

int64_t GraspDb::UpsertRobot(const RobotRecord& r) {
  Conn& c = impl_->c;
  OpScope op(c, "upsert robot into");
  impl_->RequireWritable();
  int64_t id = 0;
  Transaction([&] {
    Stmt find(c, "SELECT id FROM robots WHERE name = ? AND profile_sha256 = ? AND urdf_sha256 = ?");
    find.Bind(1, r.name).Bind(2, r.profile_sha256).Bind(3, r.urdf_sha256);
    if (find.Step()) {
      id = find.Int(0);
      return;
    }
    Stmt ins(c,
             "INSERT INTO robots (name, profile_sha256, urdf_sha256, profile_json, created_at) "
             "VALUES (?, ?, ?, ?, ?)");
    ins.Bind(1, r.name).Bind(2, r.profile_sha256).Bind(3, r.urdf_sha256).Bind(4, r.profile_json);
    ins.Bind(5, r.created_at.empty() ? UtcNowIso8601() : r.created_at);
    ins.Run();
    id = sqlite3_last_insert_rowid(c.db);
  });
  return id;
}

int64_t GraspDb::UpsertObject(const ObjectRecord& o) {
  Conn& c = impl_->c;
  OpScope op(c, "upsert object into");
  impl_->RequireWritable();
  if (!(o.scale > 0) || !(o.torque_scale > 0) || !o.p_OM_O.allFinite()) {
    c.Throw(StrCat("object '", o.name, "': scale and torque_scale must be > 0, com finite"));
  }
  int64_t id = 0;
  Transaction([&] {
    Stmt find(c, "SELECT id, mesh_sha256, scale FROM objects WHERE name = ?");
    find.Bind(1, o.name);
    const std::string now = UtcNowIso8601();
    if (find.Step()) {
      id = find.Int(0);
      if (find.Text(1) != o.mesh_sha256 || find.Double(2) != o.scale) {
        Stmt n(c, "SELECT count(*) FROM grasps WHERE object_id = ?");
        n.Bind(1, id);
        n.Step();
        if (n.Int(0) > 0) {
          c.Throw(StrCat("object '", o.name, "': mesh sha256/scale differ from the stored ",
                                 "ones and ", n.Int(0), " grasps refer to the stored mesh"));
        }
      }
      Stmt up(c,
              "UPDATE objects SET mesh_path = ?, mesh_sha256 = ?, scale = ?, com_x = ?, com_y = ?, "
              "com_z = ?, torque_scale = ?, updated_at = ? WHERE id = ?");
      up.Bind(1, o.mesh_path).Bind(2, o.mesh_sha256).Bind(3, o.scale).Bind(4, o.p_OM_O.x());
      up.Bind(5, o.p_OM_O.y()).Bind(6, o.p_OM_O.z()).Bind(7, o.torque_scale).Bind(8, now).Bind(9, id);
      up.Run();
      return;
    }
    Stmt ins(c,
             "INSERT INTO objects (name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, "
             "torque_scale, status, error, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    ins.Bind(1, o.name).Bind(2, o.mesh_path).Bind(3, o.mesh_sha256).Bind(4, o.scale);
    ins.Bind(5, o.p_OM_O.x()).Bind(6, o.p_OM_O.y()).Bind(7, o.p_OM_O.z()).Bind(8, o.torque_scale);
    ins.Bind(9, ObjectStatusName(o.status)).Bind(10, o.error).Bind(11, now);
    ins.Run();
    id = sqlite3_last_insert_rowid(c.db);
  });
  return id;
}

std::optional<ObjectRecord> GraspDb::FindObject(const std::string& name) const {
  OpScope op(impl_->c, "read object from");
  Stmt s(impl_->c, (std::string("SELECT ") + kObjectColumns + " FROM objects WHERE name = ?").c_str());
  s.Bind(1, name);
  if (!s.Step()) return std::nullopt;
  return ReadObjectRow(s);
}

std::optional<ObjectRecord> GraspDb::ReadObject(int64_t object_id) const {
  OpScope op(impl_->c, "read object from");
  Stmt s(impl_->c, (std::string("SELECT ") + kObjectColumns + " FROM objects WHERE id = ?").c_str());
  s.Bind(1, object_id);
  if (!s.Step()) return std::nullopt;
  return ReadObjectRow(s);
}

std::vector<ObjectRecord> GraspDb::ListObjects() const {
  OpScope op(impl_->c, "list objects in");
  Stmt s(impl_->c, (std::string("SELECT ") + kObjectColumns + " FROM objects ORDER BY id").c_str());
  std::vector<ObjectRecord> out;
  while (s.Step()) out.push_back(ReadObjectRow(s));
  return out;
}

std::vector<RobotRecord> GraspDb::ListRobots() const {
  OpScope op(impl_->c, "list robots in");
  Stmt s(impl_->c,
         "SELECT id, name, profile_sha256, urdf_sha256, profile_json, created_at FROM robots "
         "ORDER BY id");
  std::vector<RobotRecord> out;
  while (s.Step()) {
    out.push_back(RobotRecord{s.Int(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Text(5)});
  }
  return out;
}

void GraspDb::SetObjectStatus(int64_t object_id, ObjectStatus status, const std::string& error) {
  Conn& c = impl_->c;
  OpScope op(c, "set object status in");
  impl_->RequireWritable();
  Stmt s(c, "UPDATE objects SET status = ?, error = ?, updated_at = ? WHERE id = ?");
  s.Bind(1, ObjectStatusName(status)).Bind(2, error).Bind(3, UtcNowIso8601()).Bind(4, object_id);
  s.Run();
  if (sqlite3_changes(c.db) != 1) c.Throw(StrCat("no object with id ", object_id));
}

int64_t GraspDb::BeginRun(RunRecord r) {
  Conn& c = impl_->c;
  OpScope op(c, "begin run in");
  impl_->RequireWritable();
  if (r.version.empty()) r.version = Version();
  if (r.git_sha.empty()) r.git_sha = GitSha();
  if (r.host.empty()) r.host = HostName();
  if (r.cpu.empty()) r.cpu = CpuModel();
  if (r.started_at.empty()) r.started_at = UtcNowIso8601();
  Stmt s(c,
         "INSERT INTO runs (robot_id, params, seed, threads, version, git_sha, host, cpu, started_at) "
         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.robot_id).Bind(2, r.params_json).Bind(3, static_cast<int64_t>(r.seed)).Bind(4, r.threads);
  s.Bind(5, r.version).Bind(6, r.git_sha).Bind(7, r.host).Bind(8, r.cpu).Bind(9, r.started_at);
  s.Run();
  return sqlite3_last_insert_rowid(c.db);
}

void GraspDb::FinishRun(int64_t run_id, const std::string& stats_json) {
  Conn& c = impl_->c;
  OpScope op(c, "finish run in");
  impl_->RequireWritable();
  Stmt s(c, "UPDATE runs SET finished_at = ?, stats = ? WHERE id = ?");
  s.Bind(1, UtcNowIso8601()).Bind(2, stats_json).Bind(3, run_id);
  s.Run();
  if (sqlite3_changes(c.db) != 1) c.Throw(StrCat("no run with id ", run_id));
}

std::optional<RunRecord> GraspDb::ReadRun(int64_t run_id) const {
  OpScope op(impl_->c, "read run from");
  Stmt s(impl_->c, (std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = ?").c_str());
  s.Bind(1, run_id);
  if (!s.Step()) return std::nullopt;
  return ReadRunRow(s);
}

std::vector<RunRecord> GraspDb::ListRuns() const {
  OpScope op(impl_->c, "list runs in");
  Stmt s(impl_->c, (std::string("SELECT ") + kRunColumns + " FROM runs ORDER BY id").c_str());
  std::vector<RunRecord> out;
  while (s.Step()) out.push_back(ReadRunRow(s));
  return out;
}

void GraspDb::UpsertRunStats(const RunObjectStats& t) {
  Conn& c = impl_->c;
  OpScope op(c, "write run stats into");
  impl_->RequireWritable();
  Stmt s(c, (std::string("INSERT OR REPLACE INTO run_object_stats (") + kStatsColumns +
             ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
                .c_str());
  s.Bind(1, t.run_id).Bind(2, t.object_id).Bind(3, t.attempts).Bind(4, t.valid_grasps);
  s.Bind(5, t.bimanual_candidates).Bind(6, t.bimanual_hypotheses).Bind(7, t.planning_time_s);
  s.Bind(8, t.cluster_count).Bind(9, t.cluster_time_s).Bind(10, t.wrench_count);
  s.Bind(11, t.wrench_time_s).Bind(12, t.collision_count).Bind(13, t.collision_time_s);
  s.Bind(14, t.extra_json);
  s.Run();
}

std::vector<RunObjectStats> GraspDb::ReadRunStats(int64_t run_id) const {
  OpScope op(impl_->c, "read run stats from");
  Stmt s(impl_->c, (std::string("SELECT ") + kStatsColumns +
                    " FROM run_object_stats WHERE run_id = ? ORDER BY object_id")
                       .c_str());
  s.Bind(1, run_id);
  std::vector<RunObjectStats> out;
  while (s.Step()) {
    RunObjectStats t;
    t.run_id = s.Int(0);
    t.object_id = s.Int(1);
    t.attempts = s.Int(2);
    t.valid_grasps = s.Int(3);
    t.bimanual_candidates = s.Int(4);
    t.bimanual_hypotheses = s.Int(5);
    t.planning_time_s = s.Double(6);
    t.cluster_count = s.Int(7);
    t.cluster_time_s = s.Double(8);
    t.wrench_count = s.Int(9);
    t.wrench_time_s = s.Double(10);
    t.collision_count = s.Int(11);
    t.collision_time_s = s.Double(12);
    t.extra_json = s.Text(13);
    out.push_back(std::move(t));
  }
  return out;
}

void GraspDb::SetRestPoses(int64_t object_id, const std::vector<RestPoseRecord>& poses) {
  impl_->RequireWritable();
  Conn& c = impl_->c;
  for (const auto& p : poses) {
    if (!(p.probability >= 0 && p.probability <= 1))
      c.Throw(StrCat("rest pose ", p.pose, " of object ", object_id, ": probability ", p.probability, " not in [0, 1]"));
    if (!UnitLength(p.X_SO.qw, p.X_SO.qx, p.X_SO.qy, p.X_SO.qz))
      c.Throw(StrCat("rest pose ", p.pose, " of object ", object_id, ": quaternion is not unit"));
    for (double v : {p.X_SO.x, p.X_SO.y, p.X_SO.z})
      if (!std::isfinite(v)) c.Throw(StrCat("rest pose ", p.pose, " of object ", object_id, ": non-finite position"));
  }
  Transaction([&] {
    {
      Stmt del(c, "DELETE FROM rest_poses WHERE object_id = ?");
      del.Bind(1, object_id);
      del.Run();
    }
    Stmt ins(c, "INSERT INTO rest_poses (object_id, pose, probability, x, y, z, qw, qx, qy, qz) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& p : poses) {
      ins.Bind(1, object_id).Bind(2, p.pose).Bind(3, p.probability);
      BindPose(ins, 4, p.X_SO);
      ins.Run();
    }
  });
}

std::vector<RestPoseRecord> GraspDb::ReadRestPoses(int64_t object_id) const {
  Stmt s(impl_->c, "SELECT object_id, pose, probability, x, y, z, qw, qx, qy, qz FROM rest_poses "
                   "WHERE object_id = ? ORDER BY pose");
  s.Bind(1, object_id);
  std::vector<RestPoseRecord> out;
  while (s.Step()) {
    RestPoseRecord r;
    r.object_id = s.Int(0);
    r.pose = s.Int(1);
    r.probability = s.Double(2);
    ReadPose(s, 3, &r.X_SO);
    out.push_back(r);
  }
  return out;
}

void GraspDb::SetRunSpan(int64_t run_id, const std::string& started_at,
                         const std::optional<std::string>& finished_at,
                         const std::optional<std::string>& stats_json) {
  Conn& c = impl_->c;
  OpScope op(c, "update run in");
  impl_->RequireWritable();
  Stmt s(c, "UPDATE runs SET started_at = ?, finished_at = ?, stats = ? WHERE id = ?");
  s.Bind(1, started_at).Bind(2, finished_at).Bind(3, stats_json).Bind(4, run_id);
  s.Run();
  if (sqlite3_changes(c.db) != 1) c.Throw(StrCat("no run with id ", run_id));
}

}  // namespace bigrasp::db
