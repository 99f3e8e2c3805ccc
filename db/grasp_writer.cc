#include "db/grasp_writer.h"

#include <algorithm>
#include <chrono>

#include "core/error.h"

namespace bigrasp::db {

GraspWriter::GraspWriter(const std::string& path, GraspWriterOptions options)
    : db_(GraspDb::Open(path, OpenMode::kReadWrite)), options_(options) {
  if (options_.max_batch == 0) options_.max_batch = 1;
  if (options_.max_queued == 0) options_.max_queued = 1;
  thread_ = std::thread([this] { Run(); });
}

GraspWriter::~GraspWriter() {
  try {
    Close();
  } catch (...) {
    // Close() reports errors; a destructor must not throw.
  }
}

void GraspWriter::ThrowIfFailed() {
  if (error_) std::rethrow_exception(error_);
}

void GraspWriter::Push(std::vector<GraspRecord> grasps) {
  if (grasps.empty()) return;
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [&] { return error_ || closed_ || queued_grasps_ < options_.max_queued; });
  ThrowIfFailed();
  if (closed_) Fail("grasp writer '", db_.path(), "': push after Close()");
  queued_grasps_ += grasps.size();
  queue_.push_back(Item{std::move(grasps), nullptr, nullptr});
  ++pushed_items_;
  work_cv_.notify_one();
}

void GraspWriter::Push(GraspRecord grasp) {
  std::vector<GraspRecord> v;
  v.push_back(std::move(grasp));
  Push(std::move(v));
}

void GraspWriter::PushOp(std::function<void(GraspDb&)> op) {
  std::unique_lock<std::mutex> lock(mu_);
  ThrowIfFailed();
  if (closed_) Fail("grasp writer '", db_.path(), "': push after Close()");
  queue_.push_back(Item{{}, std::move(op), nullptr});
  ++pushed_items_;
  work_cv_.notify_one();
}

void GraspWriter::RunOp(std::function<void(GraspDb&)> op) {
  auto op_error = std::make_shared<std::exception_ptr>();
  int64_t target = 0;
  {
    std::unique_lock<std::mutex> lock(mu_);
    ThrowIfFailed();
    if (closed_) Fail("grasp writer '", db_.path(), "': push after Close()");
    queue_.push_back(Item{{}, std::move(op), op_error});
    target = ++pushed_items_;
    work_cv_.notify_one();
  }
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [&] { return error_ || done_items_ >= target; });
  ThrowIfFailed();
  if (*op_error) std::rethrow_exception(*op_error);
}

void GraspWriter::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t target = pushed_items_;
  done_cv_.wait(lock, [&] { return error_ || done_items_ >= target; });
  ThrowIfFailed();
}

GraspWriterStats GraspWriter::Close() {
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (!closed_) {
      closed_ = true;
      stop_ = true;
      work_cv_.notify_one();
    }
  }
  if (thread_.joinable()) thread_.join();
  std::unique_lock<std::mutex> lock(mu_);
  ThrowIfFailed();
  return stats_;
}

GraspWriterStats GraspWriter::Stats() const {
  std::unique_lock<std::mutex> lock(mu_);
  return stats_;
}

void GraspWriter::Run() {
  for (;;) {
    std::vector<GraspRecord> batch;
    std::function<void(GraspDb&)> op;
    std::shared_ptr<std::exception_ptr> op_error;
    int64_t taken = 0;
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stop_ and drained
      if (queue_.front().op) {
        op = std::move(queue_.front().op);
        op_error = std::move(queue_.front().op_error);
        queue_.pop_front();
        taken = 1;
      } else {
        while (!queue_.empty() && !queue_.front().op &&
               (batch.empty() || batch.size() + queue_.front().grasps.size() <= options_.max_batch)) {
          auto& g = queue_.front().grasps;
          queued_grasps_ -= g.size();
          if (batch.empty()) {
            batch = std::move(g);
          } else {
            batch.insert(batch.end(), std::make_move_iterator(g.begin()), std::make_move_iterator(g.end()));
          }
          queue_.pop_front();
          ++taken;
        }
      }
    }
    done_cv_.notify_all();  // queue space freed
    try {
      if (op && op_error) {
        try {
          op(db_);
        } catch (const StorageError&) {
          throw;  // the storage failed: the writer stops
        } catch (const Error&) {
          *op_error = std::current_exception();  // refused: RunOp's caller sees it, the writer goes on
        }
      } else if (op) {
        op(db_);
      } else {
        std::stable_sort(batch.begin(), batch.end(), [](const GraspRecord& a, const GraspRecord& b) {
          return std::tie(a.run_id, a.object_id, a.attempt) < std::tie(b.run_id, b.object_id, b.attempt);
        });
        int64_t out_of_order = 0;
        for (const auto& g : batch) {
          auto [it, fresh] = max_attempt_.try_emplace({g.run_id, g.object_id}, g.attempt);
          if (!fresh) {
            if (g.attempt < it->second) ++out_of_order;
            it->second = std::max(it->second, g.attempt);
          }
        }
        const auto t0 = std::chrono::steady_clock::now();
        const InsertResult r = db_.InsertGrasps(batch);
        const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::unique_lock<std::mutex> lock(mu_);
        stats_.inserted += r.inserted;
        stats_.skipped += r.skipped;
        stats_.transactions += 1;
        stats_.out_of_order += out_of_order;
        stats_.busy_s += dt;
        stats_.max_commit_s = std::max(stats_.max_commit_s, dt);
      }
    } catch (...) {
      std::unique_lock<std::mutex> lock(mu_);
      error_ = std::current_exception();
      queue_.clear();
      queued_grasps_ = 0;
      done_cv_.notify_all();
      return;
    }
    std::unique_lock<std::mutex> lock(mu_);
    done_items_ += taken;
    done_cv_.notify_all();
  }
}

}  // namespace bigrasp::db
