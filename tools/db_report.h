// `bigrasp db report`: what a grasp database holds per object and for the whole library (grasps,
// attempts, yield, times, final status and reason, epsilon histogram), as text and as a static,
// self-contained HTML page (docs/database.md, "Report").
//
// The data (BuildLibraryReport) is kept apart from its formatting (FormatReportText,
// FormatReportHtml) so that other tools and tests can use the numbers. Depends on bigrasp_db (and
// interop for the file-name rule);
// the pictures are made by the caller (tools/cmd_db_report.cc, with the renderer) and passed in.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "interop/exports.h"

namespace bigrasp::tools {

/// Counts of values in fixed bins (the same bins for every database, so reports compare).
struct Histogram {
  /// Bin k is [edges[k], edges[k + 1]); the last edge is +inf (an open last bin).
  std::vector<double> edges;
  std::vector<int64_t> counts;  // edges.size() - 1 entries
  int64_t below = 0;            // values < edges[0] (or NaN): none for a sound database
  int64_t Total() const;
  void Add(double v);
};
/// The epsilon bins: 0.01 wide up to 0.1 (where most force-closure grasps of the bundled robots
/// lie, docs/hand_closing.md), then [0.1, 0.2) and [0.2, inf).
Histogram EpsilonHistogram();

struct ObjectReport {
  int64_t id = 0;
  std::string name;
  db::ObjectStatus status = db::ObjectStatus::kPending;
  std::string reason;               // objects.error: the error of 'failed', the reason of 'exhausted'
  int64_t grasps = 0;               // stored grasps (all runs; CountGrasps)
  int64_t attempts = 0;             // run_object_stats.attempts, summed over runs
  bool has_stats = false;           // some run has a run_object_stats row for the object
  double planning_time_s = 0;       // run_object_stats.planning_time_s summed (thread-seconds)
  std::optional<double> wall_time_s;  // extra "wall_time_s" summed over the runs that have it
  Histogram epsilon = EpsilonHistogram();
  /// Physics verdicts (schema 5, `bigrasp validate`): per protocol, (grasps checked, grasps that hold).
  std::map<std::string, std::pair<int64_t, int64_t>> physics;

  /// grasps / attempts (NaN without attempts).
  double Yield() const;
  /// planning_time_s / grasps (thread-seconds per stored grasp; NaN without grasps).
  double TimePerGrasp() const;
};

struct LibraryReport {
  std::string db_path;
  std::vector<ObjectReport> objects;        // ordered by object id
  std::map<db::ObjectStatus, int64_t> by_status;
  int64_t grasps = 0, attempts = 0;
  double planning_time_s = 0;
  std::optional<double> wall_time_s;        // sum over the objects that have one
  Histogram epsilon = EpsilonHistogram();   // all grasps of all objects

  double Yield() const;  // grasps / attempts (NaN without attempts)
};

/// Reads everything the report shows from `gdb` (one pass over the grasps' epsilons).
LibraryReport BuildLibraryReport(const db::GraspDb& gdb);

/// The text report: a summary line, one row per object, the epsilon histogram as text bars.
std::string FormatReportText(const LibraryReport& report);

/// The picture of one object in the HTML page: either a file beside index.html (relative path) or
/// a note saying why there is none.
struct ReportPicture {
  std::string file;  // relative to the page's folder; empty = no picture
  std::string note;  // shown instead of / under the picture (plain text; escaped on output)
};

/// The whole HTML page (UTF-8, inline CSS and SVG, no external resource). `pictures` is indexed
/// like report.objects (missing entries: no picture); `page_note` (plain text, may be empty) is
/// shown above the table, e.g. why there are no pictures. `viewer_html` (may be empty) is inserted
/// before the objects table: the 3D view's section (tools/cmd_db_report.cc).
std::string FormatReportHtml(const LibraryReport& report, const std::vector<ReportPicture>& pictures,
                             const std::string& page_note, const std::string& viewer_html = "");

/// `text` with & < > " ' replaced by entities and control characters (other than tab) by U+FFFD,
/// safe in HTML text and quoted attribute values.
std::string EscapeHtml(const std::string& text);

/// The file name of an object (interop/exports.h: the one rule of the report and the exports).
using interop::SafeFileStem;

/// Writes `contents` to `path` through `path`.tmp and a rename, so that a failed write leaves no
/// half-written file. Throws Error "db report: ..." naming the file.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace bigrasp::tools
