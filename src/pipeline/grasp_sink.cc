#include "pipeline/grasp_sink.h"

#include <nlohmann/json.hpp>

#include <filesystem>

#include "core/error.h"
#include "core/hash.h"
#include "db/digest.h"

namespace bigrasp::pipeline {

int64_t FindRun(const db::GraspDb& gdb, int64_t robot_id, uint64_t seed, const std::string& params_json) {
  int64_t run_id = 0;
  for (const db::RunRecord& r : gdb.ListRuns())
    if (r.robot_id == robot_id && r.seed == seed && db::SameParams(r.params_json, params_json)) run_id = r.id;
  return run_id;
}

int64_t FindRobot(const db::GraspDb& gdb, const db::RobotRecord& robot) {
  for (const db::RobotRecord& r : gdb.ListRobots())
    if (r.name == robot.name && r.profile_sha256 == robot.profile_sha256 && r.urdf_sha256 == robot.urdf_sha256)
      return r.id;
  return 0;
}

std::optional<int64_t> ObjectComplete(const db::GraspDb& gdb, const CompleteQuery& q) {
  const int64_t run_id = FindRun(gdb, FindRobot(gdb, q.robot), q.seed, q.params_json);
  if (run_id == 0) return std::nullopt;
  const std::optional<db::ObjectRecord> o = gdb.FindObject(q.name);
  if (!o || o->status != db::ObjectStatus::kDone || o->mesh_sha256 != q.mesh_sha256 || o->scale != q.scale) {
    return std::nullopt;
  }
  for (const db::RunObjectStats& s : gdb.ReadRunStats(run_id)) {
    if (s.object_id == o->id && s.valid_grasps >= q.grasps) return s.valid_grasps;
  }
  return std::nullopt;
}

std::optional<int64_t> DbSink::Complete(const CompleteQuery& query) {
  std::optional<int64_t> out;
  writer_->RunOp([&](db::GraspDb& gdb) { out = ObjectComplete(gdb, query); });
  return out;
}

nlohmann::json ParseStatsExtra(const db::RunObjectStats& stats) {
  const std::string where = "stats of run " + std::to_string(stats.run_id) + ", object " + std::to_string(stats.object_id);
  if (stats.extra_json.empty()) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(stats.extra_json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    Fail(where, ": damaged extra JSON (not a JSON object): '", stats.extra_json.substr(0, 60), "'");
  }
  return j;
}

StoredResume ParseStoredResume(const db::RunObjectStats& stats) {
  const std::string where = "stats of run " + std::to_string(stats.run_id) + ", object " + std::to_string(stats.object_id);
  const nlohmann::json extra = ParseStatsExtra(stats);
  auto count = [&](const char* key) -> uint64_t {
    const nlohmann::json& v = extra.at(key);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0)) {
      Fail(where, ": damaged resume state: '", key, "' is ", v.dump(), ", not a non-negative integer");
    }
    return v.get<uint64_t>();
  };
  StoredResume r;
  const bool has_next = extra.contains("next_attempt"), has_streak = extra.contains("streak");
  if (has_next != has_streak) {
    Fail(where, ": damaged resume state: '", has_next ? "next_attempt" : "streak", "' without '",
         has_next ? "streak" : "next_attempt", "'");
  }
  if (has_next) {
    r.positioned = true;
    r.next_attempt = count("next_attempt");
    r.streak = count("streak");
  }
  if (extra.contains("rest_grasps_before")) r.rest_grasps_before = static_cast<int64_t>(count("rest_grasps_before"));
  return r;
}

ResumeState ReadResumeState(db::GraspDb& gdb, int64_t run_id, int64_t object_id) {
  ResumeState r;
  r.run_id = run_id;
  r.object_id = object_id;
  r.prev.run_id = run_id;
  r.prev.object_id = object_id;
  bool found = false;
  for (const auto& s : gdb.ReadRunStats(run_id))
    if (s.object_id == object_id) {
      r.prev = s;
      found = true;
    }
  if (!found) return r;
  const StoredResume stored = ParseStoredResume(r.prev);
  r.rest_grasps_before = stored.rest_grasps_before;
  if (stored.positioned) {
    // The counters cover attempts [0, next_attempt) exactly (a checkpoint is written only after
    // the grasps before it); grasps a killed session stored beyond it are found again and skipped
    // by the database, so the counters stay exact.
    r.first_attempt = stored.next_attempt;
    r.streak = stored.streak;
  } else {  // counters from before schema 2 (no streak): continue after the last grasp
    const int64_t last = gdb.MaxAttempt(run_id, object_id);
    r.first_attempt = last >= 0 ? static_cast<uint64_t>(last) + 1 : 0;
  }
  db::GraspFilter f;
  f.run_id = run_id;
  f.object_id = object_id;
  f.attempt_below = static_cast<int64_t>(r.first_attempt);
  r.have = gdb.CountGrasps(f);
  return r;
}

DbSink::DbSink(const std::string& db_path, db::GraspWriterOptions options) : path_(db_path) {
  { db::GraspDb::Open(db_path, db::OpenMode::kCreate); }  // creates the file and schema if missing
  writer_ = std::make_unique<db::GraspWriter>(db_path, options);
}

DbSink::~DbSink() = default;

ResumeState DbSink::Begin(const ObjectBegin& b) {
  ResumeState out;
  writer_->RunOp([&b, &out](db::GraspDb& gdb) {  // a refused object throws here, the writer goes on
    const int64_t robot_id = gdb.UpsertRobot(b.robot);
    const int64_t object_id = gdb.UpsertObject(b.object);
    if (!b.rest_poses.empty()) gdb.SetRestPoses(object_id, b.rest_poses);
    int64_t run_id = FindRun(gdb, robot_id, b.seed, b.params_json);
    if (run_id == 0) {
      db::RunRecord run;
      run.robot_id = robot_id;
      run.params_json = b.params_json;
      run.seed = b.seed;
      run.threads = b.threads;
      run_id = gdb.BeginRun(run);
      out.run_id = run_id;
      out.object_id = object_id;
      out.prev.run_id = run_id;
      out.prev.object_id = object_id;
    } else {
      out = ReadResumeState(gdb, run_id, object_id);
    }
    gdb.SetObjectStatus(object_id, db::ObjectStatus::kRunning);
  });
  return out;
}

void DbSink::Push(db::GraspRecord grasp) { writer_->Push(std::move(grasp)); }

void DbSink::Checkpoint(const db::RunObjectStats& stats) {
  writer_->PushOp([row = stats](db::GraspDb& gdb) { gdb.UpsertRunStats(row); });
}

void DbSink::Finish(const ObjectFinish& f) {
  writer_->PushOp([f](db::GraspDb& gdb) {
    gdb.Transaction([&] {
      if (f.stats) gdb.UpsertRunStats(*f.stats);
      gdb.SetObjectStatus(f.object_id, f.status, f.reason);
      db::GraspFilter all;
      all.run_id = f.run_id;
      gdb.FinishRun(f.run_id, nlohmann::json{{"grasps", gdb.CountGrasps(all)}}.dump());
    });
  });
  writer_->Flush();
}

std::string DbSink::Failed(const db::ObjectRecord& object, const std::string& error) {
  db::ObjectRecord o = object;
  std::error_code ec;
  if (!o.mesh_path.empty()) o.mesh_path = std::filesystem::absolute(o.mesh_path).lexically_normal().string();
  if (o.mesh_sha256.empty() && std::filesystem::is_regular_file(o.mesh_path, ec)) {
    try {
      o.mesh_sha256 = Sha256File(o.mesh_path);
    } catch (const Error&) {
      // unreadable: identified by its path below
    }
  }
  std::string note;
  writer_->RunOp([&o, &error, &note](db::GraspDb& gdb) {  // the writer's connection, in call order
    const std::optional<db::ObjectRecord> existing = gdb.FindObject(o.name);
    if (!existing) {
      o.status = db::ObjectStatus::kFailed;
      o.error = error;
      gdb.SetObjectStatus(gdb.UpsertObject(o), db::ObjectStatus::kFailed, error);
      return;
    }
    const bool same = o.mesh_sha256.empty() ? existing->mesh_path == o.mesh_path : existing->mesh_sha256 == o.mesh_sha256;
    if (!same) {
      note = "object '" + o.name + "' (" + o.mesh_path + ") not recorded as failed: its name belongs to another mesh ('" +
             existing->mesh_path + "'), whose row is left as it is";
      return;
    }
    gdb.SetObjectStatus(existing->id, db::ObjectStatus::kFailed, error);
  });
  return note;
}

db::GraspWriterStats DbSink::Close() { return writer_->Close(); }
}  // namespace bigrasp::pipeline
