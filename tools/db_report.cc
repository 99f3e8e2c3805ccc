#include "tools/db_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "core/error.h"

namespace bigrasp::tools {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// printf into a std::string (the report's columns are fixed-width).
template <typename... Args>
std::string Format(const char* fmt, Args... args) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), fmt, args...);
  return buf;
}

std::string Percent(double fraction) {
  return std::isfinite(fraction) ? Format("%.1f %%", 100.0 * fraction) : std::string("-");
}
std::string Seconds(double s) { return std::isfinite(s) ? Format("%.2f", s) : std::string("-"); }
std::string Seconds(const std::optional<double>& s) { return s ? Seconds(*s) : std::string("-"); }

std::string BinLabel(const Histogram& h, size_t k) {
  if (!std::isfinite(h.edges[k + 1])) return Format(">= %.2f", h.edges[k]);
  return Format("%.2f-%.2f", h.edges[k], h.edges[k + 1]);
}

// One line, no control characters: a stored reason is one line already; this guards the text
// report's layout against a foreign writer.
std::string OneLine(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return out;
}

const char* StatusColour(db::ObjectStatus s) {
  switch (s) {
    case db::ObjectStatus::kDone: return "#1b7f3b";
    case db::ObjectStatus::kExhausted: return "#b06f00";
    case db::ObjectStatus::kFailed: return "#c0262d";
    case db::ObjectStatus::kInterrupted: return "#6a3fb5";
    case db::ObjectStatus::kRunning: return "#1f63b5";
    case db::ObjectStatus::kPending: return "#6b6b6b";
  }
  return "#6b6b6b";
}

// The histogram as an inline SVG bar chart. `small` leaves out the axis labels (the table's
// per-object chart); the title element gives every bar's range and count on hover.
std::string HistogramSvg(const Histogram& h, bool small) {
  const int bins = static_cast<int>(h.counts.size());
  const int w = small ? 132 : 720, ht = small ? 36 : 220;
  const int left = small ? 2 : 44, right = small ? 2 : 10, top = small ? 2 : 12, bottom = small ? 2 : 44;
  const double plot_w = w - left - right, plot_h = ht - top - bottom;
  const int64_t peak = std::max<int64_t>(1, *std::max_element(h.counts.begin(), h.counts.end()));
  const double bar = plot_w / bins;
  std::ostringstream o;
  o << "<svg class=\"" << (small ? "hist-small" : "hist") << "\" width=\"" << w
    << "\" height=\"" << ht << "\" viewBox=\"0 0 " << w << " " << ht << "\" role=\"img\">";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plot_w << "\" height=\"" << plot_h
    << "\" fill=\"#f4f6f8\"/>";
  for (int k = 0; k < bins; ++k) {
    const double bh = plot_h * static_cast<double>(h.counts[k]) / static_cast<double>(peak);
    const double x = left + k * bar + (small ? 0.5 : 2.0), y = top + plot_h - bh;
    o << Format("<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#2f6db5\">", x, y,
                std::max(1.0, bar - (small ? 1.0 : 4.0)), bh)
      << "<title>epsilon " << BinLabel(h, k) << ": " << h.counts[k] << "</title></rect>";
    if (!small) {
      const double cx = left + (k + 0.5) * bar;
      if (h.counts[k] > 0)
        o << Format("<text x=\"%.1f\" y=\"%.1f\" class=\"n\">%lld</text>", cx, y - 3, static_cast<long long>(h.counts[k]));
      o << Format("<text x=\"%.1f\" y=\"%d\" class=\"t\">%s</text>", cx, top + static_cast<int>(plot_h) + 14,
                  std::isfinite(h.edges[k + 1]) ? Format("%.2f", h.edges[k]).c_str()
                                                : Format("&#8805;%.2f", h.edges[k]).c_str());
    }
  }
  if (!small) {
    o << Format("<text x=\"%.1f\" y=\"%d\" class=\"t\">epsilon (bin start)</text>", left + plot_w / 2, ht - 6);
    o << Format("<text x=\"%d\" y=\"%d\" class=\"a\">%lld</text>", left - 4, top + 10, static_cast<long long>(peak));
    o << Format("<text x=\"%d\" y=\"%d\" class=\"a\">0</text>", left - 4, top + static_cast<int>(plot_h));
  }
  o << "</svg>";
  return o.str();
}

}  // namespace

int64_t Histogram::Total() const {
  int64_t n = below;
  for (int64_t c : counts) n += c;
  return n;
}

void Histogram::Add(double v) {
  if (!(v >= edges.front())) {  // also NaN
    ++below;
    return;
  }
  const auto it = std::upper_bound(edges.begin(), edges.end(), v);
  ++counts[static_cast<size_t>(it - edges.begin()) - 1];
}

Histogram EpsilonHistogram() {
  Histogram h;
  for (int k = 0; k <= 10; ++k) h.edges.push_back(0.01 * k);
  h.edges.push_back(0.2);
  h.edges.push_back(std::numeric_limits<double>::infinity());
  h.counts.assign(h.edges.size() - 1, 0);
  return h;
}

double ObjectReport::Yield() const {
  return attempts > 0 ? static_cast<double>(grasps) / static_cast<double>(attempts) : kNaN;
}
double ObjectReport::TimePerGrasp() const { return grasps > 0 ? planning_time_s / static_cast<double>(grasps) : kNaN; }
double LibraryReport::Yield() const {
  return attempts > 0 ? static_cast<double>(grasps) / static_cast<double>(attempts) : kNaN;
}

namespace {
LibraryReport BuildLibraryReportInSnapshot(const db::GraspDb& gdb);
}  // namespace

LibraryReport BuildLibraryReport(const db::GraspDb& gdb) {
  LibraryReport r;
  // One snapshot: counts, counters and histograms agree while a plan appends to the database.
  gdb.ReadSnapshot([&] { r = BuildLibraryReportInSnapshot(gdb); });
  return r;
}

namespace {
LibraryReport BuildLibraryReportInSnapshot(const db::GraspDb& gdb) {
  LibraryReport r;
  r.db_path = gdb.path();
  std::map<int64_t, size_t> index;
  for (const db::ObjectRecord& o : gdb.ListObjects()) {
    ObjectReport ob;
    ob.id = o.id;
    ob.name = o.name;
    ob.status = o.status;
    ob.reason = o.error;
    db::GraspFilter f;
    f.object_id = o.id;
    ob.grasps = gdb.CountGrasps(f);
    index[o.id] = r.objects.size();
    r.objects.push_back(std::move(ob));
  }
  std::sort(r.objects.begin(), r.objects.end(), [](const ObjectReport& a, const ObjectReport& b) { return a.id < b.id; });
  for (size_t i = 0; i < r.objects.size(); ++i) index[r.objects[i].id] = i;
  for (const db::RunRecord& run : gdb.ListRuns()) {
    for (const db::RunObjectStats& st : gdb.ReadRunStats(run.id)) {
      const auto it = index.find(st.object_id);
      if (it == index.end()) continue;  // foreign key: cannot happen in a sound file
      ObjectReport& ob = r.objects[it->second];
      ob.has_stats = true;
      ob.attempts += st.attempts;
      ob.planning_time_s += st.planning_time_s;
      // extra is JSON by the schema's CHECK; a row a foreign tool wrote badly only loses its wall time.
      const nlohmann::json extra = nlohmann::json::parse(st.extra_json.empty() ? "{}" : st.extra_json, nullptr, false);
      if (extra.is_object() && extra.contains("wall_time_s") && extra["wall_time_s"].is_number())
        ob.wall_time_s = ob.wall_time_s.value_or(0.0) + extra["wall_time_s"].get<double>();
    }
  }
  for (const db::PhysicsRecord& v : gdb.ReadPhysics(std::nullopt)) {
    const std::optional<db::GraspRecord> g = gdb.ReadGrasp(v.grasp_id);
    if (!g) continue;
    const auto it = index.find(g->object_id);
    if (it == index.end()) continue;
    auto& share = r.objects[it->second].physics[v.protocol];
    ++share.first;
    share.second += v.holds ? 1 : 0;
  }
  for (ObjectReport& ob : r.objects) {
    if (ob.grasps > 0) {
      db::GraspFilter f;
      f.object_id = ob.id;
      gdb.ForEachGrasp(f, [&](const db::GraspRecord& g) {
        ob.epsilon.Add(g.epsilon);
        r.epsilon.Add(g.epsilon);
      });
    }
    ++r.by_status[ob.status];
    r.grasps += ob.grasps;
    r.attempts += ob.attempts;
    r.planning_time_s += ob.planning_time_s;
    if (ob.wall_time_s) r.wall_time_s = r.wall_time_s.value_or(0.0) + *ob.wall_time_s;
  }
  return r;
}
}  // namespace

namespace {

std::string StatusSummary(const LibraryReport& r) {
  std::string s;
  for (const auto& [status, n] : r.by_status) {
    if (!s.empty()) s += ", ";
    s += std::to_string(n) + " " + db::ObjectStatusName(status);
  }
  return s.empty() ? "none" : s;
}

std::string SummaryLine(const LibraryReport& r) {
  std::string line = r.db_path + ": " + std::to_string(r.objects.size()) + " objects (" + StatusSummary(r) + "), " +
                     std::to_string(r.grasps) + " grasps in " + std::to_string(r.attempts) + " attempts (yield " +
                     Percent(r.Yield()) + "), planning " + Seconds(r.planning_time_s) + " thread-s";
  if (r.wall_time_s) line += ", " + Seconds(r.wall_time_s) + " wall-s";
  return line;
}

}  // namespace

std::string FormatReportText(const LibraryReport& r) {
  std::ostringstream o;
  o << SummaryLine(r) << "\n";
  size_t name_w = 6;
  for (const auto& ob : r.objects) name_w = std::max(name_w, std::min<size_t>(ob.name.size(), 48));
  const int nw = static_cast<int>(name_w);
  o << Format("%-*s  %-11s %7s %9s %8s %10s %9s %9s  %s\n", nw, "object", "status", "grasps", "attempts", "yield",
              "thread-s", "wall-s", "s/grasp", "reason");
  for (const auto& ob : r.objects) {
    o << Format("%-*s  %-11s %7lld %9lld %8s %10s %9s %9s", nw, OneLine(ob.name).c_str(), db::ObjectStatusName(ob.status),
                static_cast<long long>(ob.grasps), static_cast<long long>(ob.attempts), Percent(ob.Yield()).c_str(),
                Seconds(ob.planning_time_s).c_str(), Seconds(ob.wall_time_s).c_str(), Seconds(ob.TimePerGrasp()).c_str());
    if (!ob.reason.empty()) o << "  " << OneLine(ob.reason);
    o << "\n";
  }
  for (const auto& ob : r.objects)
    for (const auto& [protocol, share] : ob.physics)
      o << Format("physics '%s': %s: %lld of %lld checked grasps hold (%s)\n", protocol.c_str(), OneLine(ob.name).c_str(),
                  static_cast<long long>(share.second), static_cast<long long>(share.first),
                  Percent(static_cast<double>(share.second) / static_cast<double>(share.first)).c_str());
  const Histogram& h = r.epsilon;
  o << "epsilon of all " << h.Total() << " grasps:\n";
  const int64_t peak = std::max<int64_t>(1, *std::max_element(h.counts.begin(), h.counts.end()));
  for (size_t k = 0; k < h.counts.size(); ++k) {
    const int len = static_cast<int>(std::lround(40.0 * static_cast<double>(h.counts[k]) / static_cast<double>(peak)));
    o << Format("  %-10s |%-40s %lld\n", BinLabel(h, k).c_str(), std::string(static_cast<size_t>(len), '#').c_str(),
                static_cast<long long>(h.counts[k]));
  }
  if (h.below > 0) o << Format("  %-10s  %lld\n", "< 0 or NaN", static_cast<long long>(h.below));
  return o.str();
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) {
          out += "&#xFFFD;";
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string FormatReportHtml(const LibraryReport& r, const std::vector<ReportPicture>& pictures,
                             const std::string& page_note, const std::string& viewer_html) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>bigrasp report: " << EscapeHtml(r.db_path) << "</title>\n"
    << "<style>\n"
       "body{font-family:sans-serif;margin:24px;color:#1d1d1f;background:#fff}\n"
       "h1{font-size:22px;margin:0 0 6px}h2{font-size:17px;margin:22px 0 8px}\n"
       ".summary{margin:4px 0 14px}.note{background:#fff6d6;border:1px solid #e6c65a;padding:6px 10px;display:inline-block}\n"
       "table{border-collapse:collapse;font-size:14px}\n"
       "th,td{border:1px solid #d0d4d8;padding:5px 8px;vertical-align:top;text-align:left}\n"
       "th{background:#eef1f4}td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\n"
       ".status{color:#fff;border-radius:4px;padding:2px 7px;font-weight:bold;white-space:nowrap}\n"
       ".reason{max-width:360px;font-size:13px;color:#444;overflow-wrap:anywhere}\n"
       "img.pic{width:420px;height:auto;border:1px solid #d0d4d8;display:block}\n"
       "svg text{font-family:sans-serif;font-size:11px;fill:#333}svg text.t,svg text.n{text-anchor:middle}\n"
       "svg text.a{text-anchor:end}\n"
       "#bigrasp-canvas{border:1px solid #d0d4d8}#bigrasp-grasps tr[data-grasp]{cursor:pointer}\n"
       "#bigrasp-grasps tr.picked td{background:#ffe9a8}\n"
       "</style>\n</head>\n<body>\n";
  o << "<h1>Grasp database report</h1>\n";
  o << "<div class=\"summary\">" << EscapeHtml(SummaryLine(r)) << "</div>\n";
  if (!page_note.empty()) o << "<div class=\"note\">" << EscapeHtml(page_note) << "</div>\n";
  o << "<h2>Epsilon of all " << r.epsilon.Total() << " grasps</h2>\n" << HistogramSvg(r.epsilon, false) << "\n";
  bool any_physics = false;
  for (const auto& ob : r.objects) any_physics = any_physics || !ob.physics.empty();
  if (any_physics) {
    o << "<h2>Physics check (bigrasp validate)</h2>\n<table>\n<tr><th>object</th><th>protocol</th><th>checked</th>"
         "<th>hold</th><th>share</th></tr>\n";
    for (const auto& ob : r.objects)
      for (const auto& [protocol, share] : ob.physics)
        o << "<tr><td>" << EscapeHtml(ob.name) << "</td><td>" << EscapeHtml(protocol) << "</td><td class=\"num\">"
          << share.first << "</td><td class=\"num\">" << share.second << "</td><td class=\"num\">"
          << Percent(static_cast<double>(share.second) / static_cast<double>(share.first)) << "</td></tr>\n";
    o << "</table>\n";
  }
  o << viewer_html;
  o << "<h2>Objects</h2>\n<table>\n<tr><th>object</th><th>status</th><th>grasps</th><th>attempts</th><th>yield</th>"
       "<th>planning<br>thread-s</th><th>wall-s</th><th>s / grasp</th><th>epsilon</th><th>reason / picture</th></tr>\n";
  for (size_t i = 0; i < r.objects.size(); ++i) {
    const ObjectReport& ob = r.objects[i];
    o << "<tr><td>" << EscapeHtml(ob.name) << "</td><td><span class=\"status\" style=\"background:"
      << StatusColour(ob.status) << "\">" << db::ObjectStatusName(ob.status) << "</span></td>"
      << "<td class=\"num\">" << ob.grasps << "</td><td class=\"num\">" << ob.attempts << "</td><td class=\"num\">"
      << Percent(ob.Yield()) << "</td><td class=\"num\">" << Seconds(ob.planning_time_s) << "</td><td class=\"num\">"
      << Seconds(ob.wall_time_s) << "</td><td class=\"num\">" << Seconds(ob.TimePerGrasp()) << "</td><td>"
      << (ob.grasps > 0 ? HistogramSvg(ob.epsilon, true) : std::string("-")) << "</td><td>";
    if (!ob.reason.empty()) o << "<div class=\"reason\">" << EscapeHtml(ob.reason) << "</div>";
    if (i < pictures.size()) {
      const ReportPicture& p = pictures[i];
      if (!p.file.empty())
        o << "<a href=\"" << EscapeHtml(p.file) << "\"><img class=\"pic\" src=\"" << EscapeHtml(p.file)
          << "\" alt=\"grasps of " << EscapeHtml(ob.name) << "\"></a>";  // the link: full size
      if (!p.note.empty()) o << "<div class=\"reason\">" << EscapeHtml(p.note) << "</div>";
    }
    o << "</td></tr>\n";
  }
  o << "</table>\n</body>\n</html>\n";
  return o.str();
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) Fail("db report: cannot write '", tmp, "'");
    out << contents;
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      Fail("db report: write to '", tmp, "' failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    Fail("db report: cannot rename '", tmp, "' to '", path, "'");
  }
}

}  // namespace bigrasp::tools
