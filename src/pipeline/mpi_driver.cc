#include "pipeline/mpi_driver.h"

#include <mpi.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <thread>

#include "core/error.h"
#include "core/hash.h"
#include "core/strings.h"
#include "db/grasp_db.h"
#include "pipeline/grasp_sink.h"
#include "pipeline/wire.h"
#include "reach/robot_maps.h"

namespace bigrasp::pipeline {
namespace {

// Message tags. Worker -> rank 0:
constexpr int kReady = 1;       // wants an object
constexpr int kBegin = 2;       // ObjectBegin; answered with kBeginReply
constexpr int kGrasps = 3;      // a batch of grasp records
constexpr int kCheckpoint = 4;  // RunObjectStats
constexpr int kFinish = 5;      // ObjectFinish; answered with kAck once durable
constexpr int kFailed = 6;      // Failure
constexpr int kReport = 7;      // ObjectReport: the worker's object is over
constexpr int kHeartbeat = 8;
// Rank 0 -> worker:
constexpr int kWork = 20;        // int64: library index, or -1 = no more work
constexpr int kBeginReply = 21;  // BeginReply
constexpr int kAck = 22;

constexpr int64_t kNoWork = -1;           // kWork payload: no more objects
constexpr int64_t kNoWorkPeerDied = -2;   // no more objects, and a rank died: end without MPI_Finalize

constexpr size_t kGraspBatch = 32;  // grasps per kGrasps message (rank 0 batches transactions anyway)

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Send(const wire::Bytes& b, int dest, int tag) {
  MPI_Send(b.data(), static_cast<int>(b.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}
void SendEmpty(int dest, int tag) { MPI_Send(nullptr, 0, MPI_BYTE, dest, tag, MPI_COMM_WORLD); }

wire::Bytes Recv(int source, int tag, MPI_Status* status_out = nullptr) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  wire::Bytes b(static_cast<size_t>(n));
  MPI_Recv(b.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (status_out) *status_out = st;
  return b;
}

// ---- worker side -------------------------------------------------------------------------------

// Sends everything to rank 0 (one object at a time).
class MpiWorkerSink final : public GraspSink {
 public:
  ResumeState Begin(const ObjectBegin& begin) override {
    Send(wire::EncodeBegin(begin), 0, kBegin);
    const wire::BeginReply r = wire::DecodeBeginReply(Recv(0, kBeginReply));
    if (!r.ok) Fail(r.error);
    return r.state;
  }
  void Push(db::GraspRecord grasp) override {
    batch_.push_back(std::move(grasp));
    if (batch_.size() >= kGraspBatch) SendBatch();
  }
  void Checkpoint(const db::RunObjectStats& stats) override {
    SendBatch();
    Send(wire::EncodeStats(stats), 0, kCheckpoint);
  }
  void Finish(const ObjectFinish& finish) override {
    SendBatch();
    Send(wire::EncodeFinish(finish), 0, kFinish);
    Recv(0, kAck);
  }
  std::optional<int64_t> Complete(const CompleteQuery&) override { return std::nullopt; }  // rank 0 decided
  std::string Failed(const db::ObjectRecord& object, const std::string& error) override {
    SendBatch();
    Send(wire::EncodeFailure({object, error}), 0, kFailed);
    failed_sent_ = true;
    return "";  // rank 0 records it and logs what it could not record
  }
  bool failed_sent() const { return failed_sent_; }

 private:
  void SendBatch() {
    if (batch_.empty()) return;
    Send(wire::EncodeGrasps(batch_), 0, kGrasps);
    batch_.clear();
  }
  std::vector<db::GraspRecord> batch_;
  bool failed_sent_ = false;
};

// With MPI_THREAD_MULTIPLE, sends rank 0 a heartbeat every 2 s from its own thread until stopped
// or destroyed (RAII: an exception that leaves RunWorker, such as an InternalError, joins the
// thread on its way instead of destroying a joinable std::thread, which is std::terminate).
class HeartbeatThread {
 public:
  explicit HeartbeatThread(bool enabled) {
    if (!enabled) return;
    thread_ = std::thread([this] {
      while (alive_) {
        SendEmpty(0, kHeartbeat);
        for (int i = 0; i < 20 && alive_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~HeartbeatThread() { Stop(); }
  HeartbeatThread(const HeartbeatThread&) = delete;
  HeartbeatThread& operator=(const HeartbeatThread&) = delete;
  void Stop() {
    alive_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::atomic<bool> alive_{true};
  std::thread thread_;
};

int RunWorker(const PlanSetup& setup, const std::vector<LibraryEntry>& lib, const MpiPlanOptions& options,
              const PlanLog& log, const std::atomic<bool>* stop, int rank, bool threaded_heartbeat,
              bool* peer_died_out) {
  PlanLog wlog;  // info lines prefixed with the rank; no progress lines (rank 0 reports progress)
  if (log.info) wlog.info = [&log, rank](const std::string& line) { log.info(StrPrintf("rank %d: %s", rank, line.c_str())); };
  HeartbeatThread heartbeat(threaded_heartbeat);
  PlanHooks hooks = rank == options.hooks_rank ? options.hooks : PlanHooks{};
  bool peer_died = false;
  double last_tick = Now();
  if (!threaded_heartbeat) {
    hooks.on_tick = [&last_tick] {
      if (Now() - last_tick >= 2.0) {
        SendEmpty(0, kHeartbeat);
        last_tick = Now();
      }
    };
  }
  for (;;) {
    SendEmpty(0, kReady);
    int64_t index = kNoWork;
    MPI_Recv(&index, 1, MPI_INT64_T, 0, kWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index == kNoWorkPeerDied) peer_died = true;
    if (index < 0 || index >= static_cast<int64_t>(lib.size())) break;
    const LibraryEntry& entry = lib[static_cast<size_t>(index)];
    MpiWorkerSink sink;
    wire::ObjectReport rep;
    rep.name = entry.name;
    const double t0 = Now();
    try {
      const ObjectResult r = PlanObject(setup, entry, sink, wlog, stop, hooks);
      rep.outcome = r.outcome;
      rep.reason = r.reason;
      rep.grasps = r.grasps;
      rep.thread_seconds = r.session.stats.t_total;
    } catch (const Error& e) {
      if (!sink.failed_sent()) {
        db::ObjectRecord o;
        o.name = entry.name;
        o.mesh_path = entry.path;
        o.scale = entry.scale;
        sink.Failed(o, e.what());
      }
      rep.outcome = ObjectOutcome::kFailed;
      rep.reason = e.what();
    }
    rep.seconds = Now() - t0;
    Send(wire::EncodeReport(rep), 0, kReport);
  }
  heartbeat.Stop();
  *peer_died_out = peer_died;  // RunMpiPlan ends without MPI_Finalize (it would wait for the dead rank)
  return 0;
}

// ---- rank 0 ------------------------------------------------------------------------------------

struct WorkerState {
  int64_t object = -1;   // library index being planned, or -1
  double last_heard = 0;
  bool retired = false;  // told there is no more work
  bool dead = false;     // silent for too long: its object was re-queued, its messages are dropped
};

// Objects already complete in the database for this run (ObjectComplete: the single process's
// decision too): not handed out again, so a resumed job does not recompute their medial axes.
std::map<std::string, bool> CompleteObjects(const std::string& db_path, const PlanSetup& setup,
                                            const std::vector<LibraryEntry>& lib) {
  std::map<std::string, bool> done;
  if (!std::filesystem::exists(db_path)) return done;
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  for (const LibraryEntry& e : lib) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(e.path, ec)) continue;  // the worker reports it
    CompleteQuery q{setup.robot, setup.params_json, setup.spec.seed, e.name.empty() ? FileStem(e.path) : e.name,
                    Sha256File(e.path), e.scale,
                    setup.spec.grasps};
    if (ObjectComplete(gdb, q)) done[e.name] = true;
  }
  return done;
}

int RunRankZero(const PlanSetup& setup, const std::vector<LibraryEntry>& lib, const MpiPlanOptions& options,
                const PlanLog& log, const std::atomic<bool>* stop, int size, bool* peer_died) {
  const auto complete = CompleteObjects(options.db, setup, lib);
  DbSink sink(options.db);
  std::deque<size_t> queue;
  int skipped = 0;
  for (const size_t i : CostOrder(lib)) {
    if (complete.count(lib[i].name)) {
      ++skipped;
    } else {
      queue.push_back(i);
    }
  }
  log.Info(StrPrintf("mpi: %d ranks (rank 0 writes %s, %d plan), %zu objects (%d already done), params sha256 %s",
                  size, options.db.c_str(), size - 1, lib.size(), skipped, setup.params_sha256.substr(0, 12).c_str()));
  std::vector<WorkerState> ws(static_cast<size_t>(size));
  const double t_start = Now();
  for (auto& w : ws) w.last_heard = t_start;
  int active = size - 1;
  int done = skipped, exhausted = 0, failed = 0, interrupted = 0, requeued = 0;
  int64_t grasps = 0;
  double thread_seconds = 0;  // the workers' planning thread time (their reports)
  double last_status = t_start;
  // Idle workers wait while others are busy: a busy worker may die and its object come back.
  std::vector<int> idle;
  auto send_work = [&](int w, int64_t index) { MPI_Send(&index, 1, MPI_INT64_T, w, kWork, MPI_COMM_WORLD); };
  auto dispatch = [&] {
    const bool stopping = stop != nullptr && stop->load();
    while (!idle.empty() && !queue.empty() && !stopping) {
      const int w = idle.back();
      idle.pop_back();
      ws[w].object = static_cast<int64_t>(queue.front());
      queue.pop_front();
      send_work(w, ws[w].object);
    }
    bool busy = false;
    for (int w = 1; w < size; ++w) busy = busy || (!ws[w].dead && ws[w].object >= 0);
    if (stopping || (queue.empty() && !busy)) {
      // After a rank died, MPI_Finalize would wait for it: the retired workers then end without it
      // (kNoWorkPeerDied), as rank 0 does.
      bool any_dead = false;
      for (int v = 1; v < size; ++v) any_dead = any_dead || ws[v].dead;
      for (const int w : idle) {
        ws[w].retired = true;
        --active;
        send_work(w, any_dead ? kNoWorkPeerDied : kNoWork);
      }
      idle.clear();
    }
  };
  while (active > 0) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    const double now = Now();
    if (!flag) {
      for (int w = 1; w < size; ++w) {
        WorkerState& s = ws[w];
        if (s.dead || s.retired || s.object < 0 || now - s.last_heard <= options.worker_timeout_s) continue;
        s.dead = true;
        --active;
        ++requeued;
        queue.push_front(static_cast<size_t>(s.object));
        log.Info(StrPrintf("mpi: rank %d silent for %.0f s while planning %s: re-queued it (the object resumes from "
                        "its last checkpoint)",
                        w, now - s.last_heard, lib[static_cast<size_t>(s.object)].name.c_str()));
        s.object = -1;
        dispatch();
      }
      if (stop != nullptr && stop->load()) dispatch();
      if (now - last_status >= 10.0) {
        last_status = now;
        int planning = 0;
        for (int w = 1; w < size; ++w) planning += ws[w].object >= 0 ? 1 : 0;
        log.Info(StrPrintf("mpi: %d/%zu objects over (%d done, %d exhausted, %d failed), %d planning, %zu queued, "
                        "%lld grasps, %.1f grasps/s, %.0f s",
                        done + exhausted + failed + interrupted, lib.size(), done, exhausted, failed, planning,
                        queue.size(), static_cast<long long>(grasps), grasps / std::max(now - t_start, 1e-9),
                        now - t_start));
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    const int w = st.MPI_SOURCE;
    const wire::Bytes msg = Recv(w, st.MPI_TAG);
    WorkerState& s = ws[w];
    s.last_heard = now;
    if (s.dead) {  // a rank taken for dead that speaks again: keep it from blocking, store nothing
      if (st.MPI_TAG == kReady) {
        const int64_t none = kNoWork;
        MPI_Send(&none, 1, MPI_INT64_T, w, kWork, MPI_COMM_WORLD);
      } else if (st.MPI_TAG == kBegin) {
        wire::BeginReply r;
        r.ok = false;
        r.error = "mpi: this rank was taken for dead and its object re-queued";
        Send(wire::EncodeBeginReply(r), w, kBeginReply);
      } else if (st.MPI_TAG == kFinish) {
        SendEmpty(w, kAck);
      }
      continue;
    }
    switch (st.MPI_TAG) {
      case kReady:
        idle.push_back(w);
        dispatch();
        break;
      case kBegin: {
        wire::BeginReply r;
        try {
          r.state = sink.Begin(wire::DecodeBegin(msg));
        } catch (const db::StorageError&) {
          throw;  // the database cannot be written (disk full): the job stops with that one line
        } catch (const Error& e) {
          r.ok = false;
          r.error = e.what();
        }
        Send(wire::EncodeBeginReply(r), w, kBeginReply);
        break;
      }
      case kGrasps:
        for (auto& g : wire::DecodeGrasps(msg)) sink.Push(std::move(g));
        break;
      case kCheckpoint: sink.Checkpoint(wire::DecodeStats(msg)); break;
      case kFinish:
        sink.Finish(wire::DecodeFinish(msg));
        SendEmpty(w, kAck);
        break;
      case kFailed: {
        const wire::Failure f = wire::DecodeFailure(msg);
        const std::string note = sink.Failed(f.object, f.error);
        if (!note.empty()) log.Info("mpi: " + note);
        break;
      }
      case kReport: {
        const wire::ObjectReport r = wire::DecodeReport(msg);
        const int64_t reported = s.object;
        s.object = -1;
        switch (r.outcome) {
          case ObjectOutcome::kDone: ++done; break;
          case ObjectOutcome::kExhausted: ++exhausted; break;
          case ObjectOutcome::kFailed: ++failed; break;
          case ObjectOutcome::kInterrupted: ++interrupted; break;
          case ObjectOutcome::kNotStarted:  // stopped before it began: back in the queue, counted as not started
            if (reported >= 0) queue.push_front(static_cast<size_t>(reported));
            break;
        }
        grasps += r.grasps;
        thread_seconds += r.thread_seconds;
        std::printf("planned %lld grasps for %s into %s (rank %d) in %.1f s; %s%s%s\n",
                    static_cast<long long>(r.grasps), r.name.c_str(), options.db.c_str(), w, r.seconds,
                    ObjectOutcomeName(r.outcome), r.reason.empty() ? "" : ": ", r.reason.c_str());
        std::fflush(stdout);
        break;
      }
      case kHeartbeat: break;
      default: log.Info(StrPrintf("mpi: unexpected message tag %d from rank %d (ignored)", st.MPI_TAG, w));
    }
  }
  const db::GraspWriterStats wst = sink.Close();
  const double wall = Now() - t_start;
  const int not_started = static_cast<int>(queue.size());
  std::printf("library (mpi, %d ranks): %zu objects: %d done, %d exhausted, %d failed, %d interrupted, %d not "
              "started; %lld grasps written in %.1f s (rank 0 busy writing %.2f s, %.0f grasps/s while writing; "
              "%d objects re-queued; workers' planning threads busy %.1f s)\n",
              size, lib.size(), done, exhausted, failed, interrupted, not_started,
              static_cast<long long>(wst.inserted), wall, wst.busy_s, wst.InsertsPerSecond(), requeued, thread_seconds);
  std::fflush(stdout);
  int dead = 0;
  for (int w = 1; w < size; ++w) dead += ws[w].dead ? 1 : 0;
  *peer_died = dead > 0;  // RunMpiPlan then ends the job without MPI_Finalize
  // The library's status, whether a worker died or not: 130 when an object was not planned to its
  // end (interrupted, or still queued when no worker was left), 0 otherwise.
  return (stop != nullptr && stop->load()) || not_started > 0 || interrupted > 0 ? 130 : 0;
}

}  // namespace

int RunMpiPlan(const RunSpec& spec_in, const std::vector<LibraryEntry>& lib, const MpiPlanOptions& options,
               const PlanLog& log, const std::atomic<bool>* stop) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  try {
    if (size < 2) Fail("plan --mpi: needs at least 2 ranks (rank 0 writes the database, the others plan); got 1");
    RunSpec spec = spec_in;
    // A map to be built is built once, by rank 0, and read by the workers from a shared file.
    const bool build_map = spec.use_reach_map && spec.arms_map.empty();
    std::string map_file = options.built_map_path.empty() ? options.db + ".arms.reach" : options.built_map_path;
    if (build_map && !spec.save_arms_map.empty()) map_file = spec.save_arms_map;
    PlanSetup setup;
    int ok = 1;
    std::string error;
    if (rank == 0) {
      try {
        if (build_map) spec.save_arms_map = map_file;
        setup = MakePlanSetup(spec, log);
      } catch (const Error& e) {
        ok = 0;
        error = e.what();
      }
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!ok) {
      if (rank == 0) Fail(error);
      MPI_Finalize();
      return 1;
    }
    if (rank != 0) {
      std::shared_ptr<const ReachMap> prebuilt;
      if (build_map) {
        const RobotProfile profile = RobotProfile::Load(spec.robot);
        prebuilt = std::make_shared<const ReachMap>(LoadRobotReachMap(map_file, profile, ReachChainKind::kArms));
      }
      setup = MakePlanSetup(spec, PlanLog{}, prebuilt);
    }
    int status = 0;
    bool peer_died = false;
    if (rank == 0) {
      status = RunRankZero(setup, lib, options, log, stop, size, &peer_died);
    } else {
      status = RunWorker(setup, lib, options, log, stop, rank, provided >= MPI_THREAD_MULTIPLE, &peer_died);
    }
    if (peer_died) {
      // A worker died: MPI_Finalize would wait for it. The database is closed; the exit status is
      // the library's (rank 0: 130 if an object was left unplanned; workers: 0).
      std::fflush(stdout);
      std::fflush(stderr);
      std::_Exit(status);
    }
    MPI_Finalize();
    return status;
  } catch (const Error& e) {
    std::fprintf(stderr, "bigrasp: rank %d: %s\n", rank, e.what());
  } catch (const std::exception& e) {  // an InternalError, a JSON or allocation error: not std::terminate
    std::fprintf(stderr, "bigrasp: rank %d: internal error: %s\n", rank, e.what());
  } catch (...) {
    std::fprintf(stderr, "bigrasp: rank %d: internal error: unknown exception\n", rank);
  }
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  return 1;
}

}  // namespace bigrasp::pipeline
