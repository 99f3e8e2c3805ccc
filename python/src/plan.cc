// bigrasp._plan: Algorithm 1 over one object or a library into a grasp database, as `bigrasp plan`
// runs it (pipeline/plan_object.h: the same RunSpec, the same run identity, resumable). The plan
// runs on a worker thread with the GIL released; the calling (main) thread waits on it, hands the
// plan's messages to the Python progress callback (so the callback runs in the caller's thread),
// and checks for signals every 50 ms: Ctrl-C (KeyboardInterrupt) sets the plan's stop flag, the
// running attempts finish and are stored, the objects end 'interrupted', and the KeyboardInterrupt
// is raised once the worker has stopped (also while the arms map is built: MakePlanSetup's stop). A
// rerun of the same call resumes (docs/planner.md).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "pipeline/grasp_sink.h"
#include "pipeline/library.h"
#include "pipeline/plan_object.h"
#include "pipeline/run_spec.h"
#include "python/src/bindings.h"

namespace bigrasp::python {
namespace {

using pipeline::LibraryEntry;
using pipeline::ObjectResult;

struct Event {
  std::string kind;  // "info", "progress", "object"
  std::string line;
  std::optional<ObjectResult> result;
};

py::dict ResultDict(const ObjectResult& r) {
  py::dict d;
  d["name"] = r.name;
  d["outcome"] = pipeline::ObjectOutcomeName(r.outcome);
  d["reason"] = r.reason;
  d["run_id"] = r.run_id;
  d["object_id"] = r.object_id;
  d["grasps"] = r.grasps;
  d["planned"] = r.planned;
  d["seconds"] = r.seconds;
  d["attempts"] = r.stats.attempts;
  d["planning_time_s"] = r.stats.planning_time_s;
  d["table_one"] = r.planned && r.stats.valid_grasps > 0 ? pipeline::TableOneLine(r.stats) : std::string();
  return d;
}

py::dict EventDict(const Event& e) {
  py::dict d;
  d["kind"] = e.kind;
  d["line"] = e.line;
  if (e.result) d["result"] = ResultDict(*e.result);
  return d;
}

}  // namespace

void RegisterPlan(py::module_& m) {
  m.def(
      "_plan",
      [](const std::string& robot, const std::vector<std::string>& objects, const std::string& library,
         const std::string& db_path, int grasps, int threads, uint64_t seed, const std::string& arms_map,
         bool use_reach_map, uint64_t map_samples, bool palm, const std::string& name, double scale,
         uint64_t max_attempts, uint64_t patience, bool validate, const std::string& save_arms_map,
         const py::object& progress) {
        if (grasps < 1) ThrowArgument("plan: grasps must be >= 1");
        if (threads < 0) ThrowArgument("plan: threads must be >= 0 (0 = all cores)");
        if (!(scale > 0)) ThrowArgument("plan: scale must be > 0");
        if (!progress.is_none() && !PyCallable_Check(progress.ptr())) ThrowArgument("plan: progress must be callable");
        if (objects.empty() == library.empty()) ThrowArgument("plan: give one object mesh, a list of meshes, or a library");
        pipeline::RunSpec spec;
        spec.robot = robot;
        spec.seed = seed;
        spec.grasps = grasps;
        spec.threads = threads;
        spec.use_reach_map = use_reach_map;
        spec.arms_map = arms_map;
        spec.map_samples = map_samples;
        spec.max_attempts = max_attempts;
        spec.patience = patience;
        spec.object.scale = scale;
        spec.object.palm.enabled = palm;
        spec.validate.enabled = validate;
        spec.save_arms_map = save_arms_map;
        if (!arms_map.empty() && !std::filesystem::is_regular_file(arms_map))
          Fail("load reach map '", arms_map, "': no such file");
        std::vector<LibraryEntry> entries;
        const bool single = objects.size() == 1 && library.empty();
        if (!library.empty()) {
          if (!std::filesystem::exists(library)) Fail("plan: object library '", library, "': no such folder or manifest");
          entries = pipeline::ListLibrary(library, scale);
        } else {
          for (const std::string& o : objects) {
            if (!std::filesystem::is_regular_file(o)) Fail("load mesh '", o, "': no such file");
            entries.push_back(LibraryEntry{o, single ? name : std::string(), scale});
          }
          if (!single) {
            for (LibraryEntry& e : entries) e.name = std::filesystem::path(e.path).stem().string();
          }
        }

        std::mutex mu;
        std::condition_variable cv;
        std::deque<Event> events;
        bool done = false;
        std::exception_ptr error;
        std::atomic<bool> stop{false};
        pipeline::LibrarySummary summary;
        std::vector<std::string> warnings;
        auto push = [&](Event e) {
          std::lock_guard<std::mutex> lock(mu);
          events.push_back(std::move(e));
          cv.notify_one();
        };
        pipeline::PlanLog log;
        log.info = [&](const std::string& line) { push({"info", line, std::nullopt}); };
        log.progress = [&](const std::string& line) { push({"progress", line, std::nullopt}); };

        std::thread worker([&] {
          try {
            pipeline::PlanSetup setup;
            try {
              setup = pipeline::MakePlanSetup(spec, log, nullptr, &stop);
            } catch (const pipeline::SetupInterrupted& e) {
              push({"info", e.what(), std::nullopt});
              summary.not_started = static_cast<int>(entries.size());
              std::lock_guard<std::mutex> lock(mu);
              done = true;
              cv.notify_one();
              return;
            }
            for (const std::string& w : setup.profile->warnings()) push({"info", "warning: " + w, std::nullopt});
            pipeline::DbSink sink(db_path);
            if (single) {
              if (!stop) {
                const ObjectResult r = pipeline::PlanObject(setup, entries.front(), sink, log, &stop);
                push({"object", r.name + ": " + pipeline::ObjectOutcomeName(r.outcome), r});
                switch (r.outcome) {
                  case pipeline::ObjectOutcome::kDone: ++summary.done; break;
                  case pipeline::ObjectOutcome::kExhausted: ++summary.exhausted; break;
                  case pipeline::ObjectOutcome::kFailed: ++summary.failed; break;
                  case pipeline::ObjectOutcome::kInterrupted: ++summary.interrupted; break;
                  case pipeline::ObjectOutcome::kNotStarted: ++summary.not_started; break;
                }
                summary.grasps += r.grasps;
                summary.results.push_back(r);
              } else {
                ++summary.not_started;
              }
            } else {
              summary = pipeline::PlanLibrary(setup, entries, sink, log, &stop, [&](const ObjectResult& r) {
                push({"object", r.name + ": " + pipeline::ObjectOutcomeName(r.outcome), r});
              });
            }
            sink.Close();
          } catch (...) {
            error = std::current_exception();
          }
          std::lock_guard<std::mutex> lock(mu);
          done = true;
          cv.notify_one();
        });

        // The caller's thread: deliver events, watch for Ctrl-C, until the worker is done.
        py::object pending_error;  // a KeyboardInterrupt or the callback's exception, raised at the end
        PyObject *etype = nullptr, *evalue = nullptr, *etrace = nullptr;
        for (;;) {
          std::deque<Event> batch;
          bool finished = false;
          {
            py::gil_scoped_release release;
            std::unique_lock<std::mutex> lock(mu);
            cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done || !events.empty(); });
            batch.swap(events);
            finished = done;
          }
          if (etype == nullptr) {
            if (PyErr_CheckSignals() != 0) {
              PyErr_Fetch(&etype, &evalue, &etrace);
              stop = true;
            }
          }
          if (etype == nullptr && !progress.is_none()) {
            for (const Event& e : batch) {
              try {
                progress(EventDict(e));
              } catch (py::error_already_set& err) {
                err.restore();
                PyErr_Fetch(&etype, &evalue, &etrace);
                stop = true;
                break;
              }
            }
          }
          if (finished) break;
        }
        {
          py::gil_scoped_release release;
          worker.join();
        }
        if (etype != nullptr) {
          PyErr_Restore(etype, evalue, etrace);
          throw py::error_already_set();
        }
        if (error) std::rethrow_exception(error);
        py::dict d;
        d["done"] = summary.done;
        d["exhausted"] = summary.exhausted;
        d["failed"] = summary.failed;
        d["interrupted"] = summary.interrupted;
        d["not_started"] = summary.not_started;
        d["grasps"] = summary.grasps;
        py::list results;
        for (const ObjectResult& r : summary.results) results.append(ResultDict(r));
        d["results"] = results;
        d["objects"] = entries.size();
        return d;
      },
      py::arg("robot"), py::arg("objects"), py::arg("library"), py::arg("db"), py::arg("grasps") = 100,
      py::arg("threads") = 0, py::arg("seed") = 1, py::arg("arms_map") = "", py::arg("use_reach_map") = true,
      py::arg("map_samples") = 0, py::arg("palm") = true, py::arg("name") = "", py::arg("scale") = 1.0,
      py::arg("max_attempts") = kDefaultMaxAttempts, py::arg("patience") = kDefaultPatience,
      py::arg("validate") = false, py::arg("save_arms_map") = "", py::arg("progress") = py::none());
}

}  // namespace bigrasp::python
