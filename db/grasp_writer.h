// GraspWriter: the single writer of a grasp database during planning. Planner threads Push()
// results; one writer thread owns the SQLite connection, takes whatever is queued (up to
// max_batch grasps) and commits it as ONE transaction (group commit: a slow planner commits small
// batches promptly, a fast one gets large batches).
//
// Order (determinism of grasp ids): within a transaction the writer sorts grasps by
// (run_id, object_id, attempt). Across transactions grasps are written in push order, so the CALLER
// guarantees that, per (run, object), it pushes attempts in ascending order (e.g. a planner that
// runs attempts [k, k+n) in parallel pushes that chunk's results, sorted or not, before the next
// chunk's). A push that breaks this is still stored (attempt indices stay correct) and counted in
// GraspWriterStats::out_of_order. Attempts already stored are skipped (GraspDb::InsertGrasps).
//
// Errors: if a write fails (bad record, disk full), the writer stops; the next Push/Flush/Close
// rethrows that bigrasp::Error. Grasps committed before stay committed. RunOp's request/response
// operations (registering or failing an object) report a refusal to their caller only.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "db/grasp_db.h"
#include "db/records.h"

namespace bigrasp::db {

struct GraspWriterOptions {
  size_t max_batch = 1000;     // grasps per transaction at most (a larger single push stays whole)
  size_t max_queued = 100000;  // Push blocks while this many grasps wait (back-pressure)
};

struct GraspWriterStats {
  int64_t inserted = 0;      // grasps stored
  int64_t skipped = 0;       // attempts already stored, ignored
  int64_t transactions = 0;  // committed grasp transactions
  int64_t out_of_order = 0;  // grasps pushed with an attempt below one already written (same run, object)
  double busy_s = 0;         // wall time spent inside InsertGrasps
  double max_commit_s = 0;   // the longest single InsertGrasps (one transaction, incl. its checkpoint)
  /// inserted / busy_s (0 if nothing was written).
  double InsertsPerSecond() const { return busy_s > 0 ? inserted / busy_s : 0.0; }
};

class GraspWriter {
 public:
  /// Opens `path` (kReadWrite: create it first with GraspDb::Open(path, OpenMode::kCreate)) and
  /// starts the writer thread. Throws Error if the file cannot be opened.
  explicit GraspWriter(const std::string& path, GraspWriterOptions options = {});
  /// Close(); a pending writer error is swallowed here (call Close() to see it).
  ~GraspWriter();
  GraspWriter(const GraspWriter&) = delete;
  GraspWriter& operator=(const GraspWriter&) = delete;

  /// Thread-safe. Queues grasps for insertion; blocks while max_queued grasps are waiting.
  void Push(std::vector<GraspRecord> grasps);
  void Push(GraspRecord grasp);
  /// Thread-safe. Runs `op` on the writer's connection after everything pushed before it is
  /// committed, e.g. [id](GraspDb& db) { db.SetObjectStatus(id, ObjectStatus::kDone); }.
  void PushOp(std::function<void(GraspDb&)> op);
  /// Thread-safe. Runs `op` like PushOp and waits for it. An Error the op throws that is not a
  /// StorageError (a refused record: an object name taken by another mesh) is rethrown to this
  /// caller only and the writer goes on; a StorageError stops the writer as for any write.
  void RunOp(std::function<void(GraspDb&)> op);
  /// Blocks until everything pushed before the call is committed; rethrows a writer error.
  void Flush();
  /// Flushes, stops the thread and closes the connection; rethrows a writer error. Idempotent.
  GraspWriterStats Close();
  /// A snapshot of the counters.
  GraspWriterStats Stats() const;

 private:
  struct Item {
    std::vector<GraspRecord> grasps;
    std::function<void(GraspDb&)> op;
    std::shared_ptr<std::exception_ptr> op_error;  ///< RunOp: where a non-storage error of op goes
  };
  void Run();
  void ThrowIfFailed();  // with mu_ held

  GraspDb db_;
  GraspWriterOptions options_;
  mutable std::mutex mu_;
  std::condition_variable work_cv_;   // writer waits for items
  std::condition_variable done_cv_;   // pushers/flushers wait for progress
  std::deque<Item> queue_;
  size_t queued_grasps_ = 0;
  int64_t pushed_items_ = 0;
  int64_t done_items_ = 0;
  bool stop_ = false;
  bool closed_ = false;
  std::exception_ptr error_;
  GraspWriterStats stats_;
  std::map<std::pair<int64_t, int64_t>, int64_t> max_attempt_;  // writer thread only
  std::thread thread_;
};

}  // namespace bigrasp::db
