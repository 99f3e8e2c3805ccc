// Where a plan's results go. PlanObject (pipeline/plan_object.h) registers an object, hands over
// its grasps in attempt order and checkpoints of its counters, and ends it with a status; a
// GraspSink stores them. DbSink is the SQLite database (one writer thread, group commit:
// db/grasp_writer.h); on MPI worker ranks a sink that sends everything to rank 0, which feeds one
// DbSink (pipeline/mpi_driver.h).
//
// One sink may serve several objects at a time (rank 0 serves every worker): every call names its
// (run, object) ids, which Begin hands out.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/grasp_writer.h"
#include "db/records.h"

namespace bigrasp::pipeline {

/// What an object's plan registers: its robot, the object row (status 'running') and the run.
struct ObjectBegin {
  db::RobotRecord robot;
  db::ObjectRecord object;
  std::string params_json;  ///< the run's canonical parameters (pipeline/run_spec.h)
  uint64_t seed = 0;        ///< the run seed
  int threads = 0;          ///< provenance only
  /// The object's resting poses (plan --rest; rest_poses rows, replaced at Begin); empty: none.
  std::vector<db::RestPoseRecord> rest_poses;
};

/// The resume state a (run, object) stats row keeps in its `extra` JSON (written by
/// pipeline's StatsAfter): one typed record, one parser (ParseStoredResume).
struct StoredResume {
  bool positioned = false;          ///< next_attempt and streak stored (rows since schema 2)
  uint64_t next_attempt = 0;        ///< the counters cover attempts [0, next_attempt)
  uint64_t streak = 0;              ///< attempts without a grasp right before next_attempt
  int64_t rest_grasps_before = 0;   ///< plan --rest: grasps of the resting-pose slots before it
};

/// The stats row's `extra` as a JSON object ("" is a new row: {}). Throws Error "stats of run R,
/// object O: damaged extra JSON (...)" when it is not a JSON object.
nlohmann::json ParseStatsExtra(const db::RunObjectStats& stats);
/// Its resume fields. Throws Error naming the field when one is not a non-negative integer, or when
/// only one of next_attempt and streak is stored (a damaged row: resuming from it could repeat or
/// skip attempts).
StoredResume ParseStoredResume(const db::RunObjectStats& stats);

/// Where the object's plan starts: its ids and, for a resumed run, the stored counters.
struct ResumeState {
  int64_t run_id = 0, object_id = 0;
  db::RunObjectStats prev;      ///< stored counters of (run, object) (zeros if new)
  uint64_t first_attempt = 0;   ///< the counters cover attempts [0, first_attempt)
  uint64_t streak = 0;          ///< attempts without a grasp right before first_attempt
  int64_t have = 0;             ///< grasps stored below first_attempt
  int64_t rest_grasps_before = 0;  ///< plan --rest: StoredResume::rest_grasps_before
};

/// How an object's plan ended.
struct ObjectFinish {
  int64_t run_id = 0, object_id = 0;
  std::optional<db::RunObjectStats> stats;  ///< the final counters (none: keep the stored ones)
  db::ObjectStatus status = db::ObjectStatus::kDone;
  std::string reason;  ///< the reason of kExhausted
};

/// Is an object already complete for a run? The one decision (single process before any setup
/// cost, MPI rank 0 before handing it out): the run exists (FindRun), the object row of that name
/// has the same mesh (content hash) and scale, status 'done', and at least `grasps` grasps counted.
struct CompleteQuery {
  db::RobotRecord robot;
  std::string params_json;
  uint64_t seed = 0;
  std::string name, mesh_sha256;
  double scale = 1.0;
  int64_t grasps = 0;  ///< the run's target per object
};
/// The stored grasp count of a complete object, or nullopt.
std::optional<int64_t> ObjectComplete(const db::GraspDb& gdb, const CompleteQuery& q);

class GraspSink {
 public:
  virtual ~GraspSink() = default;
  /// ObjectComplete on the sink's database; nullopt where the sink cannot tell (MPI workers: rank 0
  /// decided before handing the object out).
  virtual std::optional<int64_t> Complete(const CompleteQuery& query) = 0;
  /// Registers robot, object and run (an identical earlier run is found and resumed) and marks the
  /// object 'running'. Throws Error if the object row conflicts (another mesh under the name).
  virtual ResumeState Begin(const ObjectBegin& begin) = 0;
  /// A grasp (record ids from Begin). Per object in ascending attempt order.
  virtual void Push(db::GraspRecord grasp) = 0;
  /// The counters up to a point, stored after every grasp pushed before them (what a resume after
  /// a kill starts from).
  virtual void Checkpoint(const db::RunObjectStats& stats) = 0;
  /// Final counters and status after everything pushed before; durable when it returns.
  virtual void Finish(const ObjectFinish& finish) = 0;
  /// Records `object` as 'failed' with the one-line error: its own row (found by name, with the same
  /// mesh: the file's content hash, or its path when the file cannot be read) or a new one. A row
  /// of that name that belongs to another mesh (Begin refused the object for it) is never touched:
  /// nothing is written and the returned line says why. Returns "" when recorded. Throws
  /// db::StorageError when the database cannot be written (the caller reports the original error
  /// first).
  virtual std::string Failed(const db::ObjectRecord& object, const std::string& error) = 0;
};

/// The SQLite grasp database (created if missing). All writes go through one GraspWriter
/// connection, in call order. Thread-safe.
class DbSink final : public GraspSink {
 public:
  explicit DbSink(const std::string& db_path, db::GraspWriterOptions options = {});
  ~DbSink() override;
  std::optional<int64_t> Complete(const CompleteQuery& query) override;
  ResumeState Begin(const ObjectBegin& begin) override;
  void Push(db::GraspRecord grasp) override;
  void Checkpoint(const db::RunObjectStats& stats) override;
  void Finish(const ObjectFinish& finish) override;
  std::string Failed(const db::ObjectRecord& object, const std::string& error) override;
  /// Flushes and closes the writer (rethrows a writer error); the sink is unusable afterwards.
  db::GraspWriterStats Close();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<db::GraspWriter> writer_;
};

/// The id of the run with this identity (robot row, seed, canonical params), or 0 if none: what a
/// resume continues (DbSink::Begin) and what an MPI job checks for complete objects.
int64_t FindRun(const db::GraspDb& gdb, int64_t robot_id, uint64_t seed, const std::string& params_json);
/// The id of the robot row with robot's (name, profile_sha256, urdf_sha256), or 0 if none.
int64_t FindRobot(const db::GraspDb& gdb, const db::RobotRecord& robot);

/// The resume state of (run, object) from the stored counters (docs/planner.md, "Resume").
ResumeState ReadResumeState(db::GraspDb& gdb, int64_t run_id, int64_t object_id);

}  // namespace bigrasp::pipeline
