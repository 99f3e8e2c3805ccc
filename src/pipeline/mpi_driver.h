// `bigrasp plan --mpi`: a library run over Open MPI ranks (docs/distributed.md).
//
// Rank 0 owns the database (one DbSink) and hands out objects dynamically, largest expected cost
// first (pipeline/library.h, CostOrder); every other rank is a worker: it plans one object at a
// time with the threaded planner (PlanObject) into a sink that sends the object's registration,
// grasps (in batches), checkpoints and final status to rank 0, which writes them in its batched
// transactions as a single process does. The per-object seeds (pipeline/run_spec.h) make the rows
// the same as a single-process run whatever the number of ranks or threads.
//
// Worker death: workers send a heartbeat every 2 s (a thread, when MPI provides
// MPI_THREAD_MULTIPLE; else from the planner's progress tick). Rank 0 re-queues the object of a
// worker it has not heard from for worker_timeout_s and ignores that rank from then on; the
// re-planned object resumes from its last checkpoint like a killed single-process run. Whether the
// job survives a dead rank at all is mpirun's decision: Open MPI 4.1 aborts the whole job unless
// started with --enable-recovery. A killed job resumes like a single-process run when restarted.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "pipeline/library.h"
#include "pipeline/plan_object.h"
#include "pipeline/run_spec.h"

namespace bigrasp::pipeline {

struct MpiPlanOptions {
  std::string db;                 ///< the database rank 0 writes
  double worker_timeout_s = 60;   ///< silence of a busy worker before its object is re-queued
  /// A map that is to be built is built once by rank 0 and saved here for the workers (a shared
  /// file system); empty = "<db>.arms.reach".
  std::string built_map_path;
  PlanHooks hooks;                ///< test hooks, applied on worker rank `hooks_rank` only
  int hooks_rank = 1;
};

/// Initialises MPI, runs rank 0 or a worker, finalises MPI. Returns the process exit status
/// (0, or 130 when stopped). Needs >= 2 ranks; throws Error otherwise or on a bad input.
int RunMpiPlan(const RunSpec& spec, const std::vector<LibraryEntry>& library, const MpiPlanOptions& options,
               const PlanLog& log, const std::atomic<bool>* stop);

}  // namespace bigrasp::pipeline
