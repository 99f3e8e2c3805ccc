// RunPlanner: the deterministic, thread-pooled run over attempts (declared in planner/planner.h),
// with the per-object budget decided in attempt order and a reporter thread for progress lines.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "planner/planner.h"
#include "planner/progress.h"

namespace bigrasp {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Counters of the attempts finished so far (any order), written by the workers, read by the
// reporter. One lock per finished attempt: an attempt takes 0.1 ms to seconds, so the lock is
// never contended enough to matter.
class LiveCounters {
 public:
  void Started() { running_.fetch_add(1, std::memory_order_relaxed); }
  void Finished(const AttemptResult& r) {
    std::lock_guard<std::mutex> lock(mu_);
    ++finished_;
    if (r.grasp) ++grasps_;
    stats_.Add(r.stats);
    running_.fetch_sub(1, std::memory_order_relaxed);
  }
  void Reported(uint64_t next_attempt, uint64_t streak) {
    std::lock_guard<std::mutex> lock(mu_);
    next_attempt_ = next_attempt;
    streak_ = streak;
  }
  RunProgress Snapshot(double elapsed_s, uint64_t first_attempt) const {
    RunProgress p;
    std::lock_guard<std::mutex> lock(mu_);
    p.elapsed_s = elapsed_s;
    p.first_attempt = first_attempt;
    p.finished = finished_;
    p.running = running_.load(std::memory_order_relaxed);
    p.grasps = grasps_;
    p.stats = stats_;
    p.next_attempt = next_attempt_;
    p.streak = streak_;
    return p;
  }

 private:
  mutable std::mutex mu_;
  std::atomic<int> running_{0};
  uint64_t finished_ = 0;
  int grasps_ = 0;
  AttemptStats stats_;
  uint64_t next_attempt_ = 0, streak_ = 0;
};

// Calls on_progress every interval from its own thread until destroyed (RAII: also when an
// attempt throws). The first call comes one interval after the start.
class ProgressReporter {
 public:
  ProgressReporter(const RunOptions& ro, const LiveCounters& live, Clock::time_point t0) {
    if (!ro.on_progress) return;
    const auto interval = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(std::max(0.01, ro.progress_interval_s)));
    thread_ = std::thread([this, &ro, &live, t0, interval] {
      std::unique_lock<std::mutex> lock(mu_);
      auto due = t0 + interval;
      while (!done_) {
        if (cv_.wait_until(lock, due, [this] { return done_; })) break;
        lock.unlock();
        ro.on_progress(live.Snapshot(Seconds(t0, Clock::now()), ro.first_attempt));
        lock.lock();
        due += interval;
        const auto now = Clock::now();
        if (due < now) due = now + interval;  // a slow callback never makes calls pile up
      }
    });
  }
  ~ProgressReporter() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

RunSummary RunPlanner(const PlannerContext& context, const RunOptions& ro) {
  RunSummary sum;
  sum.next_attempt = ro.first_attempt;
  sum.streak = ro.streak;
  const auto t0 = Clock::now();
  const int threads = std::max(
      1, ro.threads > 0 ? ro.threads : static_cast<int>(std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  tbb::enumerable_thread_specific<std::unique_ptr<PlannerWorkspace>> workspaces;
  const uint64_t block = static_cast<uint64_t>(threads) * 8;
  std::vector<AttemptResult> results;
  std::vector<char> ran;
  LiveCounters live;
  live.Reported(sum.next_attempt, sum.streak);
  ProgressReporter reporter(ro, live, t0);
  auto last_checkpoint = t0;
  auto stop_requested = [&] { return ro.stop && ro.stop->load(std::memory_order_relaxed); };

  // The stopping rules, in attempt order: checked before the next attempt is reported, so the
  // run ends at the same attempt whatever the block size (thread count) or the resume point.
  auto budget_stop = [&]() -> bool {
    if (sum.grasps >= ro.target_grasps) {
      sum.stop = RunStop::kTarget;
    } else if (ro.patience > 0 && sum.streak >= ro.patience) {
      sum.stop = RunStop::kPatience;
    } else if (sum.next_attempt >= ro.max_attempts) {
      sum.stop = RunStop::kMaxAttempts;
    } else {
      return false;
    }
    return true;
  };

  while (!budget_stop()) {
    if (stop_requested()) {
      sum.stopped = true;
      sum.stop = RunStop::kStopped;
      break;
    }
    const uint64_t next = sum.next_attempt;
    // A block may run past the attempt that ends the run (at most block - 1 attempts wasted);
    // its results beyond that attempt are never reported.
    const uint64_t count = std::min(block, ro.max_attempts - next);
    results.assign(count, AttemptResult{});
    ran.assign(count, 0);
    arena.execute([&] {
      tbb::parallel_for(uint64_t{0}, count, [&](uint64_t i) {
        if (stop_requested()) return;
        auto& ws = workspaces.local();
        if (!ws) ws = std::make_unique<PlannerWorkspace>(context);
        live.Started();
        results[i] = RunAttempt(context, ro.seed, next + i, *ws);
        ran[i] = 1;
        live.Finished(results[i]);
      });
    });
    for (uint64_t i = 0; i < count && !budget_stop(); ++i) {  // report in attempt order
      if (!ran[i]) {  // stopped before this attempt started
        sum.stopped = true;
        sum.stop = RunStop::kStopped;
        break;
      }
      const AttemptResult& r = results[i];
      ++sum.attempts;
      sum.next_attempt = next + i + 1;
      sum.stats.Add(r.stats);
      if (r.grasp) {
        ++sum.grasps;
        sum.streak = 0;
      } else {
        ++sum.streak;
        ++sum.stopped_at[static_cast<int>(AttemptStopStage(r.stats))];
      }
      live.Reported(sum.next_attempt, sum.streak);
      if (ro.on_attempt && !ro.on_attempt(r)) {
        sum.stopped = true;
        sum.stop = RunStop::kStopped;
        break;
      }
      if (ro.on_checkpoint) {
        const auto now = Clock::now();
        if (Seconds(last_checkpoint, now) >= ro.checkpoint_interval_s) {
          sum.wall_seconds = Seconds(t0, now);
          ro.on_checkpoint(sum);
          last_checkpoint = now;
        }
      }
    }
    if (sum.stopped) break;
  }
  sum.wall_seconds = Seconds(t0, Clock::now());
  return sum;
}

}  // namespace bigrasp
