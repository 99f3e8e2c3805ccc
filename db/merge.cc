#include "db/merge.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <system_error>

#include "core/error.h"
#include "core/hash.h"
#include "db/digest.h"
#include "db/grasp_db.h"

namespace bigrasp::db {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

// One run identity as one source holds it (its first row of that identity).
struct SourceRun {
  std::string key;  // RunIdentity
  RobotRecord robot;
  RunRecord run;
  Json params;
};

struct Source {
  std::string path;
  bool is_out = false;
  std::vector<SourceRun> runs;  // distinct identities, by row id
};

// An object name across the sources: what must agree, and the row the merged database gets.
struct ObjectSeen {
  std::string mesh_sha256;
  double scale = 1;
  std::string first_file;  // where mesh_sha256 / scale were first seen
  ObjectRecord record;     // the chosen source's row
  std::string record_file;
  int rank = -1;
};

// Which source's row an object takes: one that planned it (counters or grasps) before one that
// only lists it, then the status that says most (a shard that planned the object says 'done', the
// others 'pending' or nothing). Ties keep the earlier source (OUT first), so a re-merge changes
// nothing.
int Rank(bool planned, ObjectStatus s) {
  int r = 0;
  switch (s) {
    case ObjectStatus::kDone: r = 5; break;
    case ObjectStatus::kExhausted: r = 4; break;
    case ObjectStatus::kFailed: r = 3; break;
    case ObjectStatus::kInterrupted: r = 2; break;
    case ObjectStatus::kRunning: r = 1; break;
    case ObjectStatus::kPending: r = 0; break;
  }
  return (planned ? 10 : 0) + r;
}

std::string Shortest(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// The first key path where two parameter documents differ ("params.ik.tol_position",
// "params.list[2]") with both values as JSON ("absent" for a missing key). Integer and float
// numbers of equal value differ (they print differently, so their canonical texts differ too).
struct Difference {
  std::string path, a, b;
};
bool FirstDifference(const Json& a, const Json& b, const std::string& path, Difference* d) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (const auto& [k, v] : a.items()) keys.insert(k);
    for (const auto& [k, v] : b.items()) keys.insert(k);
    for (const std::string& k : keys) {
      const std::string sub = path + "." + k;
      if (!a.contains(k) || !b.contains(k)) {
        *d = {sub, a.contains(k) ? a[k].dump() : "absent", b.contains(k) ? b[k].dump() : "absent"};
        return true;
      }
      if (FirstDifference(a[k], b[k], sub, d)) return true;
    }
    return false;
  }
  if (a.is_array() && b.is_array()) {
    for (size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
      const std::string sub = path + "[" + std::to_string(i) + "]";
      if (i >= a.size() || i >= b.size()) {
        *d = {sub, i < a.size() ? a[i].dump() : "absent", i < b.size() ? b[i].dump() : "absent"};
        return true;
      }
      if (FirstDifference(a[i], b[i], sub, d)) return true;
    }
    return false;
  }
  const bool a_float = a.is_number_float(), b_float = b.is_number_float();
  if (a != b || a_float != b_float) {
    *d = {path, a.dump(), b.dump()};
    return true;
  }
  return false;
}

// Names the first field in which run `x` (of file `fx`) differs from run `ref` (of file `fref`).
[[noreturn]] void FailRunsDiffer(const SourceRun& ref, const std::string& fref, const SourceRun& x,
                                 const std::string& fx) {
  const std::pair<const char*, std::pair<const std::string*, const std::string*>> robot_fields[] = {
      {"name", {&ref.robot.name, &x.robot.name}},
      {"profile_sha256", {&ref.robot.profile_sha256, &x.robot.profile_sha256}},
      {"urdf_sha256", {&ref.robot.urdf_sha256, &x.robot.urdf_sha256}}};
  for (const auto& [field, v] : robot_fields) {
    if (*v.first != *v.second)
      Fail("db merge: robots differ: robot.", field, " is '", *v.first, "' in '", fref, "' but '", *v.second,
           "' in '", fx, "'");
  }
  if (ref.run.seed != x.run.seed)
    Fail("db merge: run seeds differ: seed is ", ref.run.seed, " in '", fref, "' but ", x.run.seed, " in '", fx,
         "'");
  Difference d;
  if (FirstDifference(ref.params, x.params, "params", &d))
    Fail("db merge: run parameters differ: ", d.path, " is ", d.a, " in '", fref, "' but ", d.b, " in '", fx, "'");
  Fail("db merge: runs differ between '", fref, "' and '", fx, "'");  // unreachable: the keys differ
}

// Reads what the agreement checks need from one database (opened read-only, closed again so that
// a thousand shards never hold a thousand connections).
Source Scan(const std::string& path, bool is_out, std::map<std::string, ObjectSeen>* objects) {
  Source src;
  src.path = path;
  src.is_out = is_out;
  const GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  std::map<int64_t, RobotRecord> robots;
  for (RobotRecord& r : db.ListRobots()) robots[r.id] = std::move(r);
  std::set<std::string> keys;
  std::set<int64_t> planned;  // object ids with counters or grasps
  for (const RunRecord& r : db.ListRuns()) {
    const auto robot = robots.find(r.robot_id);
    if (robot == robots.end()) Fail("db merge: '", path, "': run ", r.id, " refers to a missing robot");
    SourceRun sr{RunIdentity(robot->second, r), robot->second, r, Json::parse(r.params_json, nullptr, false)};
    for (const RunObjectStats& t : db.ReadRunStats(r.id)) planned.insert(t.object_id);
    if (keys.insert(sr.key).second) src.runs.push_back(std::move(sr));
  }
  for (const auto& [pair, n] : db.CountGraspsByRunObject()) planned.insert(pair.second);
  for (const ObjectRecord& o : db.ListObjects()) {
    auto [it, fresh] = objects->try_emplace(o.name);
    ObjectSeen& seen = it->second;
    if (fresh) {
      seen.mesh_sha256 = o.mesh_sha256;
      seen.scale = o.scale;
      seen.first_file = path;
    } else if (seen.mesh_sha256 != o.mesh_sha256) {
      Fail("db merge: object '", o.name, "': mesh_sha256 is '", seen.mesh_sha256, "' in '", seen.first_file,
           "' but '", o.mesh_sha256, "' in '", path, "'");
    } else if (seen.scale != o.scale) {
      Fail("db merge: object '", o.name, "': scale is ", Shortest(seen.scale), " in '", seen.first_file, "' but ",
           Shortest(o.scale), " in '", path, "'");
    }
    const int rank = Rank(planned.count(o.id) > 0, o.status);
    if (rank > seen.rank) {
      seen.rank = rank;
      seen.record = o;
      seen.record_file = path;
    }
  }
  return src;
}

// SHA-256 over the grasps' content (ordered by attempt, as ReadGrasps returns them).
std::string GraspSetSha(const std::vector<GraspRecord>& grasps) {
  std::string bytes;
  for (const GraspRecord& g : grasps) bytes += GraspContent(g);
  return Sha256Hex(bytes);
}

// A (run, object) of the merged database that already has grasps or counters.
struct Present {
  std::string file;   // where its content came from (OUT or an input)
  bool has_stats = false;
  bool hashed = false;  // sha and grasps filled (computed lazily for OUT's own rows)
  std::string sha;
  int64_t grasps = 0;
};

// Errors of the db layer ("open grasp db 'x.db': no such file") as the one line of db merge.
[[noreturn]] void RethrowPrefixed(const Error& e) {
  const std::string what = e.what();
  if (what.rfind("db merge: ", 0) == 0) throw;  // called inside a catch: rethrows the original
  Fail("db merge: ", what);
}

void RemoveDbFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
}

MergeStats WriteMerge(GraspDb& db, const std::vector<Source>& sources, const std::map<std::string, ObjectSeen>& objects,
                      const std::string& out) {
  MergeStats stats;
  // ---- runs: one row per identity
  std::map<int64_t, RobotRecord> out_robots;
  for (RobotRecord& r : db.ListRobots()) out_robots[r.id] = std::move(r);
  std::map<std::string, int64_t> run_id;  // identity -> OUT run id
  std::map<int64_t, RunRecord> out_runs_before;
  for (const RunRecord& r : db.ListRuns()) {
    run_id.emplace(RunIdentity(out_robots.at(r.robot_id), r), r.id);
    out_runs_before[r.id] = r;
  }
  struct Span {
    std::string started_at;
    std::optional<std::string> finished_at;
    std::vector<std::string> merged_from;
    bool touched = false;
  };
  std::map<int64_t, Span> spans;
  for (const Source& src : sources) {
    for (const SourceRun& sr : src.runs) {
      auto it = run_id.find(sr.key);
      if (it == run_id.end()) {
        RunRecord r = sr.run;
        r.id = 0;
        r.robot_id = db.UpsertRobot(sr.robot);
        it = run_id.emplace(sr.key, db.BeginRun(r)).first;
      }
      auto [sp, fresh] = spans.try_emplace(it->second);
      Span& span = sp->second;
      if (fresh) {
        span.started_at = sr.run.started_at;
        span.finished_at = sr.run.finished_at;
        const auto before = out_runs_before.find(it->second);
        if (before != out_runs_before.end()) {
          // OUT's own run: a merge result lists its inputs; a plan's database is one itself.
          const Json st = Json::parse(before->second.stats_json.value_or("{}"), nullptr, false);
          if (st.is_object() && st.contains("merged_from") && st["merged_from"].is_array()) {
            for (const Json& f : st["merged_from"])
              if (f.is_string()) span.merged_from.push_back(f.get<std::string>());
          } else {
            span.merged_from.push_back(out);
          }
        }
      }
      span.started_at = std::min(span.started_at, sr.run.started_at);
      if (sr.run.finished_at && (!span.finished_at || *sr.run.finished_at > *span.finished_at))
        span.finished_at = sr.run.finished_at;
      if (src.is_out) continue;
      if (std::find(span.merged_from.begin(), span.merged_from.end(), src.path) == span.merged_from.end())
        span.merged_from.push_back(src.path);
      span.touched = true;
    }
  }

  // ---- objects: by name, the chosen source's row
  std::map<std::string, int64_t> object_id;
  for (const ObjectRecord& o : db.ListObjects()) object_id[o.name] = o.id;
  const std::string out_file = sources.empty() || !sources.front().is_out ? std::string() : sources.front().path;
  for (const auto& [name, seen] : objects) {
    const auto it = object_id.find(name);
    if (it == object_id.end()) {
      object_id[name] = db.UpsertObject(seen.record);  // inserts with its status and error
    } else if (seen.record_file != out_file) {
      db.UpsertObject(seen.record);
      db.SetObjectStatus(it->second, seen.record.status, seen.record.error);
    }
  }

  // ---- grasps and counters, per (run, object)
  std::map<std::pair<int64_t, int64_t>, Present> present;
  if (!out_file.empty()) {
    for (const auto& [id, r] : out_runs_before) {
      for (const RunObjectStats& t : db.ReadRunStats(id)) {
        Present& p = present[{t.run_id, t.object_id}];
        p.file = out_file;
        p.has_stats = true;
      }
    }
    for (const auto& [pair, n] : db.CountGraspsByRunObject()) present[pair].file = out_file;
  }
  for (const Source& src : sources) {
    if (src.is_out) continue;
    const GraspDb in = GraspDb::Open(src.path, OpenMode::kReadOnly);
    std::map<int64_t, RobotRecord> robots;
    for (RobotRecord& r : in.ListRobots()) robots[r.id] = std::move(r);
    std::map<int64_t, int64_t> run_map, object_map;
    std::map<int64_t, uint64_t> seed_of;
    std::map<std::pair<int64_t, int64_t>, RunObjectStats> in_stats;
    for (const RunRecord& r : in.ListRuns()) {
      run_map[r.id] = run_id.at(RunIdentity(robots.at(r.robot_id), r));
      seed_of[r.id] = r.seed;
      for (RunObjectStats& t : in.ReadRunStats(r.id)) in_stats[{t.run_id, t.object_id}] = std::move(t);
    }
    std::map<int64_t, std::string> object_name;
    for (const ObjectRecord& o : in.ListObjects()) {
      object_map[o.id] = object_id.at(o.name);
      object_name[o.id] = o.name;
      // Resting poses depend only on the mesh (checked equal above): the first input's are kept.
      const std::vector<RestPoseRecord> rest = in.ReadRestPoses(o.id);
      if (!rest.empty() && db.ReadRestPoses(object_map[o.id]).empty()) db.SetRestPoses(object_map[o.id], rest);
    }
    std::set<std::pair<int64_t, int64_t>> pairs;
    for (const auto& [pair, t] : in_stats) pairs.insert(pair);
    for (const auto& [pair, n] : in.CountGraspsByRunObject()) pairs.insert(pair);
    for (const auto& [in_run, in_object] : pairs) {
      const std::pair<int64_t, int64_t> key{run_map.at(in_run), object_map.at(in_object)};
      GraspFilter of_run;
      of_run.run_id = in_run;
      std::vector<GraspRecord> grasps = in.ReadGrasps(in_object, of_run);
      const std::string sha = GraspSetSha(grasps);
      const auto t = in_stats.find({in_run, in_object});
      auto copy_stats = [&] {
        if (t == in_stats.end()) return;
        RunObjectStats s = t->second;
        s.run_id = key.first;
        s.object_id = key.second;
        db.UpsertRunStats(s);
      };
      const auto it = present.find(key);
      if (it != present.end()) {
        Present& p = it->second;
        if (!p.hashed) {
          GraspFilter of_out_run;
          of_out_run.run_id = key.first;
          const std::vector<GraspRecord> mine = db.ReadGrasps(key.second, of_out_run);
          p.sha = GraspSetSha(mine);
          p.grasps = static_cast<int64_t>(mine.size());
          p.hashed = true;
        }
        if (p.sha != sha) {
          Fail("db merge: object '", object_name.at(in_object), "': different grasps for the same run (seed ",
               seed_of.at(in_run), ") in '", p.file, "' (", p.grasps, " grasps) and '", src.path, "' (",
               grasps.size(), " grasps)");
        }
        if (!p.has_stats && t != in_stats.end()) {
          copy_stats();
          p.has_stats = true;
        }
        ++stats.pairs_skipped;
        continue;
      }
      for (GraspRecord& g : grasps) {
        g.id = 0;
        g.run_id = key.first;
        g.object_id = key.second;
      }
      try {
        stats.grasps_added += db.InsertGrasps(grasps).inserted;
      } catch (const Error& e) {
        Fail("db merge: '", src.path, "': object '", object_name.at(in_object), "': ", e.what());
      }
      copy_stats();
      Present& p = present[key];
      p.file = src.path;
      p.has_stats = t != in_stats.end();
      p.hashed = true;
      p.sha = sha;
      p.grasps = static_cast<int64_t>(grasps.size());
    }
  }

  // ---- run spans and summaries
  for (const auto& [id, span] : spans) {
    if (!span.touched) continue;
    GraspFilter of_run;
    of_run.run_id = id;
    const Json st{{"grasps", db.CountGrasps(of_run)}, {"merged_from", span.merged_from}};
    db.SetRunSpan(id, span.started_at, span.finished_at, st.dump());
  }
  stats.objects = static_cast<int64_t>(db.ListObjects().size());
  stats.grasps = db.CountGrasps();
  std::map<int64_t, RobotRecord> robots;
  for (RobotRecord& r : db.ListRobots()) robots[r.id] = std::move(r);
  for (const RunRecord& r : db.ListRuns()) {
    GraspFilter of_run;
    of_run.run_id = r.id;
    stats.runs.push_back(
        MergedRun{robots.at(r.robot_id).name, r.seed, ParamsSha256(r.params_json), db.CountGrasps(of_run)});
  }
  return stats;
}

}  // namespace

MergeStats MergeDatabases(const std::string& out, const std::vector<std::string>& inputs) {
  if (inputs.empty()) Fail("db merge: no input databases");
  std::error_code ec;
  const bool out_exists = fs::exists(out, ec);

  // ---- read and check everything before writing anything
  std::vector<Source> sources;
  std::map<std::string, ObjectSeen> objects;
  try {
    if (out_exists) sources.push_back(Scan(out, true, &objects));
    for (const std::string& in : inputs) {
      // OUT named as an input too is already in (merging is idempotent); skip the second read.
      if (out_exists && fs::exists(in, ec) && fs::equivalent(in, out, ec)) continue;
      sources.push_back(Scan(in, false, &objects));
    }
  } catch (const Error& e) {
    RethrowPrefixed(e);
  }
  // Every run must be one of the runs of the source with the most of them (ties: the first).
  const Source* ref = &sources.front();
  for (const Source& s : sources)
    if (s.runs.size() > ref->runs.size()) ref = &s;
  std::set<std::string> ref_keys;
  for (const SourceRun& r : ref->runs) ref_keys.insert(r.key);
  for (const Source& s : sources) {
    for (const SourceRun& r : s.runs) {
      if (ref_keys.count(r.key)) continue;
      // Name the difference to the closest reference run: same robot and seed, same robot, any.
      const SourceRun* best = &ref->runs.front();
      int best_score = -1;
      for (const SourceRun& c : ref->runs) {
        const bool same_robot = c.robot.name == r.robot.name && c.robot.profile_sha256 == r.robot.profile_sha256 &&
                                c.robot.urdf_sha256 == r.robot.urdf_sha256;
        const int score = (same_robot ? 2 : 0) + (c.run.seed == r.run.seed ? 1 : 0);
        if (score > best_score) {
          best_score = score;
          best = &c;
        }
      }
      FailRunsDiffer(*best, ref->path, r, s.path);
    }
  }

  // ---- write: into OUT in one transaction, or a new OUT built beside it and renamed
  const std::string target = out_exists ? out : out + ".tmp-merge";
  if (!out_exists) RemoveDbFiles(target);  // a previous merge that was killed
  MergeStats stats;
  try {
    GraspDb db = GraspDb::Open(target, out_exists ? OpenMode::kReadWrite : OpenMode::kCreate);
    db.Transaction([&] { stats = WriteMerge(db, sources, objects, out); });
  } catch (const Error& e) {
    if (!out_exists) RemoveDbFiles(target);
    RethrowPrefixed(e);
  } catch (...) {
    if (!out_exists) RemoveDbFiles(target);
    throw;
  }
  if (!out_exists) {
    // The connection is closed: SQLite checkpointed and removed the WAL, so the file is complete.
    if (fs::exists(target + "-wal", ec)) {
      RemoveDbFiles(target);
      Fail("db merge: '", target, "': the WAL file was not checkpointed on close; nothing was written to '", out,
           "'");
    }
    fs::rename(target, out, ec);
    if (ec) {
      RemoveDbFiles(target);
      Fail("db merge: rename '", target, "' to '", out, "': ", ec.message());
    }
    RemoveDbFiles(target);  // a stray -shm
  }
  stats.inputs = static_cast<int64_t>(inputs.size());
  stats.out_existed = out_exists;
  return stats;
}

std::string FormatMergeSummary(const MergeStats& stats, const std::string& out) {
  std::string runs;
  for (const MergedRun& r : stats.runs) {
    if (!runs.empty()) runs += "; ";
    runs += "robot " + r.robot + ", run params sha256 " + r.params_sha256.substr(0, 12);
  }
  if (runs.empty()) runs = "no runs";
  std::string added;
  if (stats.out_existed) added = " (" + std::to_string(stats.grasps_added) + " new)";
  return "merged " + std::to_string(stats.grasps) + " grasps" + added + " of " + std::to_string(stats.objects) +
         " objects from " + std::to_string(stats.inputs) + (stats.inputs == 1 ? " database" : " databases") +
         " into " + out + " (" + runs + ")";
}

}  // namespace bigrasp::db
