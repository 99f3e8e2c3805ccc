// GraspDb's summary of a database: Info() counts the rows, lists robots and runs, and gives per
// object the grasp count and the epsilon and cluster-volume distributions (min, p10, median, p90,
// max, mean) and every run's Table I counters; FormatInfo() renders it as the lines `bigrasp db
// info` prints.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::OpScope;
using detail::Stmt;

namespace {

int64_t FileBytes(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_size) : 0;
}

Distribution Distribute(std::vector<double> v) {
  Distribution d;
  d.count = static_cast<int64_t>(v.size());
  if (v.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    d.min = d.p10 = d.median = d.p90 = d.max = d.mean = nan;
    return d;
  }
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[static_cast<size_t>(std::floor(f * (v.size() - 1) + 0.5))]; };
  d.min = v.front();
  d.max = v.back();
  d.p10 = q(0.1);
  d.median = q(0.5);
  d.p90 = q(0.9);
  double sum = 0;
  for (double x : v) sum += x;
  d.mean = sum / v.size();
  return d;
}

}  // namespace

// ---- inspection ---------------------------------------------------------------------------------

DbInfo GraspDb::Info() const {
  DbInfo info;
  // One snapshot: the counts, the objects and their grasps agree while a plan appends.
  ReadSnapshot([&] { info = InfoInSnapshot(); });
  return info;
}

DbInfo GraspDb::InfoInSnapshot() const {
  Conn& c = impl_->c;
  OpScope op(c, "read info from");
  DbInfo info;
  auto count = [&](const char* sql) {
    Stmt s(c, sql);
    s.Step();
    return s.Int(0);
  };
  info.path = c.path;
  info.schema_version = static_cast<int>(count("PRAGMA user_version"));
  info.file_bytes = FileBytes(c.path) + FileBytes(c.path + "-wal");
  info.robots = count("SELECT count(*) FROM robots");
  info.objects = count("SELECT count(*) FROM objects");
  info.runs = count("SELECT count(*) FROM runs");
  info.grasps = count("SELECT count(*) FROM grasps");
  info.contacts = count("SELECT coalesce(sum(length(contacts)), 0) / 27 FROM grasps");  // 27 bytes each
  info.robot_list = ListRobots();
  info.run_list = ListRuns();
  Stmt eps(c, "SELECT epsilon, cluster_volume, id FROM grasps WHERE object_id = ?");
  for (auto& o : ListObjects()) {
    ObjectInfo oi;
    std::vector<double> e, v;
    eps.Bind(1, o.id);
    while (eps.Step()) {
      e.push_back(detail::FiniteColumn(c, eps, 0, eps.Int(2), "epsilon"));  // no NaN/inf distributions
      v.push_back(detail::FiniteColumn(c, eps, 1, eps.Int(2), "cluster_volume"));
    }
    eps.Reset();
    oi.grasps = static_cast<int64_t>(e.size());
    oi.epsilon = Distribute(std::move(e));
    oi.cluster_volume = Distribute(std::move(v));
    oi.object = std::move(o);
    info.object_list.push_back(std::move(oi));
  }
  for (const auto& r : info.run_list) {
    for (auto& t : ReadRunStats(r.id)) info.stats.push_back(std::move(t));
  }
  return info;
}

std::string FormatInfo(const DbInfo& info) {
  std::ostringstream os;
  os.precision(4);
  os << "database: " << info.path << " (schema " << info.schema_version << ", " << info.file_bytes
     << " bytes)\n";
  os << "counts: " << info.robots << " robots, " << info.objects << " objects, " << info.runs
     << " runs, " << info.grasps << " grasps, " << info.contacts << " contacts\n";
  for (const auto& r : info.robot_list) {
    os << "robot " << r.id << ": " << r.name << " (profile " << r.profile_sha256.substr(0, 12)
       << ", urdf " << r.urdf_sha256.substr(0, 12) << ")\n";
  }
  for (const auto& r : info.run_list) {
    os << "run " << r.id << ": robot " << r.robot_id << ", seed " << r.seed << ", bigrasp "
       << r.version << " (" << r.git_sha << "), " << r.host << ", started " << r.started_at
       << ", " << (r.finished_at ? "finished " + *r.finished_at : std::string("not finished"))
       << "\n";
  }
  if (!info.object_list.empty()) {
    std::map<std::string, int64_t> by_status;
    for (const auto& oi : info.object_list) ++by_status[ObjectStatusName(oi.object.status)];
    os << "objects by status:";
    const char* sep = " ";
    for (ObjectStatus st : {ObjectStatus::kDone, ObjectStatus::kExhausted, ObjectStatus::kFailed,
                            ObjectStatus::kInterrupted, ObjectStatus::kRunning, ObjectStatus::kPending}) {
      const auto it = by_status.find(ObjectStatusName(st));
      if (it == by_status.end()) continue;
      os << sep << it->second << " " << it->first;
      sep = ", ";
    }
    if (by_status.count(ObjectStatusName(ObjectStatus::kRunning)))
      os << " ('running' outside a plan: the plan was killed; the same plan command resumes it)";
    os << "\n";
  }
  for (const auto& oi : info.object_list) {
    const auto& o = oi.object;
    os << "object " << o.id << ": " << o.name << " [" << ObjectStatusName(o.status) << "] "
       << oi.grasps << " grasps";
    if (oi.grasps > 0) {
      const auto& e = oi.epsilon;
      os << "; epsilon min " << e.min << " p10 " << e.p10 << " median " << e.median << " p90 "
         << e.p90 << " max " << e.max << "; cluster volume median " << oi.cluster_volume.median;
    }
    if (!o.error.empty())
      os << (o.status == ObjectStatus::kExhausted ? "; reason: " : "; error: ") << o.error;
    os << "\n";
  }
  for (const auto& t : info.stats) {
    os << "stats run " << t.run_id << " object " << t.object_id << ": " << t.valid_grasps
       << " valid of " << t.attempts << " attempts; per valid grasp " << t.TimePerValidGrasp() * 1e3
       << " ms, " << t.CandidatesPerValidGrasp() << " candidates, " << t.HypothesesPerValidGrasp()
       << " bi-grasps; per hypothesis: cluster " << t.ClusterTimePerHypothesis() * 1e3
       << " ms, wrench " << t.WrenchTimePerHypothesis() * 1e3 << " ms, collision "
       << t.CollisionTimePerCheck() * 1e3 << " ms\n";
  }
  return os.str();
}

}  // namespace bigrasp::db
