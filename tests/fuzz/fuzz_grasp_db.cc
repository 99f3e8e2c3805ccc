// libFuzzer harness: opening, verifying and reading a grasp database, as `bigrasp db info`,
// `db verify`, `db export` and `query` do it: GraspDb::Open (kReadOnly) -> Verify -> Info /
// FormatInfo -> objects, runs, run stats, resting poses, grasps and the query's summaries.
// Input: the SQLite file's bytes, written to a per-process scratch folder (no -wal / -shm files).
// A bigrasp::Error is a clean rejection; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = bigrasp::fuzz::ScratchDir("grasp_db") + "/input.db";
  for (const char* suffix : {"-wal", "-shm", "-journal"}) std::remove((path + suffix).c_str());
  bigrasp::fuzz::WriteFileOrDie(path, data, size);
  namespace db = bigrasp::db;
  try {
    const db::GraspDb g = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
    (void)g.Verify();
    (void)db::FormatInfo(g.Info());
    (void)g.ListRobots();
    for (const db::RunRecord& run : g.ListRuns()) (void)g.ReadRunStats(run.id);
    int64_t grasps_read = 0;
    for (const db::ObjectRecord& obj : g.ListObjects()) {
      (void)g.ReadRestPoses(obj.id);
      (void)g.CountObjectGrasps(obj.id, std::nullopt);
      for (const db::GraspRecord& grasp : g.ReadGrasps(obj.id)) {
        if (++grasps_read > 64) break;
        (void)g.ReadGrasp(grasp.id);
      }
      const db::Box3 box{bigrasp::Vec3::Constant(-1.0), bigrasp::Vec3::Constant(1.0)};
      for (const bool use_rtree : {false, true}) {
        g.ForEachSummary(obj.id, 0.0, box, use_rtree, [](const auto&) {});
      }
      (void)g.QueryCoaBox(obj.id, box);
    }
    std::ostringstream json, csv;
    g.Export(db::ExportFormat::kJson, json);
    g.Export(db::ExportFormat::kCsv, csv);
  } catch (const bigrasp::Error& e) {
    bigrasp::fuzz::Rejected(e.what());  // a clean rejection: one line for the user, exit 1
  }
  return 0;
}
