// Merging grasp databases: the shards of one plan job (plan --shard K/N, one database each) into
// one database whose rows (content, not row ids) are those of a single-process run of the whole
// library (docs/database.md, "db merge"; compare them with db/digest.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bigrasp::db {

struct MergedRun {
  std::string robot;          // robot name
  uint64_t seed = 0;
  std::string params_sha256;  // SHA-256 (hex) of the canonical run parameters (CanonicalParams)
  int64_t grasps = 0;         // grasps of the run in the merged database
};

struct MergeStats {
  int64_t inputs = 0;          // databases merged (the inputs; OUT not counted)
  int64_t objects = 0;         // objects in the merged database
  int64_t grasps = 0;          // grasps in the merged database
  int64_t grasps_added = 0;    // of them, copied by this merge
  int64_t pairs_skipped = 0;   // (run, object) already in OUT (or an earlier input) with identical grasps
  bool out_existed = false;    // OUT was there before (then rows were added to it)
  std::vector<MergedRun> runs;  // the merged database's runs, by id
};

/// Merges the databases `inputs` (at least one) into `out`. A missing `out` is created (built as
/// `out`.tmp-merge and renamed when complete); an existing `out` is one more input that must agree
/// and the rows are added to it in one transaction. Either way a refused or failed merge leaves
/// `out` as it was.
///
/// The inputs must agree: every run (identified by robot name, profile_sha256 and urdf_sha256, the
/// seed and the parameters JSON: RunIdentity) of every input must also be a run of the input with
/// the most runs; otherwise the error names the first differing field (robot.<field>, seed, or the
/// key path params.a.b[i]) with both values and files. Objects map by name and must have the same
/// mesh_sha256 and scale everywhere. A (run, object) that has grasps or counters in two inputs
/// must have identical grasps (then the first one's counters are kept: merging is idempotent),
/// else the error names the object and both files. Every object of every input ends in `out`;
/// its row (status, error, com, mesh path) comes from an input that planned it (has counters or
/// grasps), preferring done > exhausted > failed > interrupted > running > pending. Each merged
/// run keeps the first input's provenance except the earliest started_at and latest finished_at;
/// its stats become {"grasps": N, "merged_from": [files]}.
///
/// Throws bigrasp::Error "db merge: ..." (one line); errors of opening an input are "db merge:
/// open grasp db '<file>': <problem>".
MergeStats MergeDatabases(const std::string& out, const std::vector<std::string>& inputs);

/// "merged N grasps of M objects from K databases into OUT (robot R, run params sha256 P)"; with
/// several runs, their robots and params (12 hex digits each) comma-separated.
std::string FormatMergeSummary(const MergeStats& stats, const std::string& out);

}  // namespace bigrasp::db
