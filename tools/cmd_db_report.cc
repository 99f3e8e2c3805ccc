// bigrasp db report DB [--html DIR] [--robot PROFILE]: per object grasps, attempts, yield, times,
// final status and reason, a library summary and an epsilon histogram (tools/db_report.h); with
// --html also a static, self-contained DIR/index.html with a picture per object and a 3D view of the
// grasps (three.js; docs/database.md, "Report").
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "kinematics/robot_profile.h"
#include "tools/commands.h"
#include "tools/db_report.h"
#include "tools/grasp_gltf.h"
#include "tools/render_grasps.h"
#ifdef BIGRASP_HAVE_THREE_JS
#include "tools/report_viewer_js.h"  // generated: three.js, its GLTFLoader and OrbitControls, the viewer
#endif

namespace bigrasp::tools {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string db, html, robot;
  int posed = 4;
};

// Creates DIR and proves it writable before any work is done, so that an unwritable folder costs
// one clear line and no rendering time.
void PrepareDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) Fail("db report: cannot create the HTML folder '", dir, "': ", ec.message());
  if (!fs::is_directory(dir, ec)) Fail("db report: '", dir, "' is not a folder");
  const std::string probe = (fs::path(dir) / ".bigrasp-report-probe").string();
  {
    std::ofstream f(probe, std::ios::trunc);
    if (!f) Fail("db report: cannot write into the HTML folder '", dir, "'");
  }
  fs::remove(probe, ec);
}

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= static_cast<unsigned char>(in[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

// The 3D view (tools/report_viewer.js): three.js and the viewer beside index.html, and per object
// with grasps <stem>.glb.js (its GLB as base64: the hands and contacts of its best kViewerGrasps
// grasps by epsilon). Returns the page's section; "" (and a note) when this build has no three.js.
constexpr int kViewerGrasps = 20;
std::string WriteViewer(const db::GraspDb& gdb, const LibraryReport& report, const RobotProfile& profile,
                        const std::string& dir, int64_t* scenes) {
#ifndef BIGRASP_HAVE_THREE_JS
  (void)gdb;
  (void)report;
  (void)profile;
  (void)dir;
  (void)scenes;
  return "<div class=\"note\">No 3D view: this bigrasp was built without three.js (Debian's libjs-three; "
         "scripts/setup.sh installs it).</div>\n";
#else
  for (int f = 0; embedded::kNames[f]; ++f) {
    std::string text;
    for (int p = 0; embedded::kFiles[f][p]; ++p) text += embedded::kFiles[f][p];
    WriteFileAtomically((fs::path(dir) / embedded::kNames[f]).string(), text);
  }
  nlohmann::json objects = nlohmann::json::array();
  std::vector<std::string> taken = {"index", "three.min", "gltfloader", "orbitcontrols", "report_viewer"};
  for (const ObjectReport& ob : report.objects) {
    if (ob.grasps == 0) continue;
    const std::string stem = SafeFileStem(ob.name, ob.id, &taken) + "_3d";
    try {
      GraspGltfOptions go;
      go.links = GltfLinks::kHands;
      go.max_grasps = kViewerGrasps;
      const GraspGltf g = BuildGraspGltf(gdb, ob.name, profile, go);
      std::map<int64_t, bool> holds;
      for (const db::PhysicsRecord& p : gdb.ReadPhysics(ob.id, "dexgraspbench")) holds[p.grasp_id] = p.holds;
      nlohmann::json grasps = nlohmann::json::array();
      for (size_t i = 0; i < g.grasp_ids.size(); ++i) {
        const auto it = holds.find(g.grasp_ids[i]);
        grasps.push_back({{"id", g.grasp_ids[i]}, {"epsilon", g.epsilon[i]},
                          {"holds", it == holds.end() ? "-" : it->second ? "yes" : "no"}});
      }
      const nlohmann::json key = stem;
      WriteFileAtomically((fs::path(dir) / (stem + ".glb.js")).string(),
                          "window.BIGRASP_GLB = window.BIGRASP_GLB || {};\nwindow.BIGRASP_GLB[" + key.dump() + "] = \"" +
                              Base64(g.scene.Glb()) + "\";\n");
      objects.push_back({{"name", ob.name}, {"stem", stem}, {"grasps", grasps}});
      ++*scenes;
    } catch (const Error& e) {
      std::fprintf(stderr, "db report: warning: object '%s': no 3D view: %s\n", ob.name.c_str(), e.what());
    }
  }
  std::string list = objects.dump();
  for (size_t at = 0; (at = list.find("</", at)) != std::string::npos; at += 3) list.replace(at, 2, "<\\/");
  return "<h2>3D view</h2>\n<p><label>object <select id=\"bigrasp-object\"></select></label> "
         "<span id=\"bigrasp-status\">loading three.js ...</span></p>\n"
         "<div style=\"display:flex;gap:12px;align-items:flex-start\"><canvas id=\"bigrasp-canvas\" width=\"720\" "
         "height=\"540\"></canvas>\n<div style=\"max-height:540px;overflow:auto\"><table id=\"bigrasp-grasps\"></table>"
         "</div></div>\n<script>window.BIGRASP_OBJECTS = " + list + ";</script>\n"
         "<script src=\"three.min.js\"></script>\n<script src=\"GLTFLoader.js\"></script>\n"
         "<script src=\"OrbitControls.js\"></script>\n<script src=\"report_viewer.js\"></script>\n";
#endif
}

int RunReport(const ReportArgs& a) {
  const db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadOnly);
  std::optional<RobotProfile> profile;
  if (!a.robot.empty()) profile.emplace(RobotProfile::Load(a.robot));
  if (!a.html.empty()) PrepareDir(a.html);

  const LibraryReport report = BuildLibraryReport(gdb);
  std::cout << FormatReportText(report);
  std::cout.flush();
  if (a.html.empty()) return 0;

  // Pictures are separate PNG files referenced by relative path (not data: URIs): the page stays
  // small and loads fast, and the folder is what one copies.
  std::vector<ReportPicture> pictures(report.objects.size());
  std::string page_note;
  int64_t drawn = 0;
  if (!profile) {
    // The robots table holds the profile JSON, but its URDF path is relative to the original
    // profile file, which the database does not record; so no profile is guessed.
    page_note = "No pictures: pictures need --robot PROFILE (the robot profile the grasps were planned with).";
  } else {
    std::vector<std::string> taken = {"index"};
    int64_t with_grasps = 0, k = 0;
    for (const ObjectReport& ob : report.objects) with_grasps += ob.grasps > 0;
    for (size_t i = 0; i < report.objects.size(); ++i) {
      const ObjectReport& ob = report.objects[i];
      if (ob.grasps == 0) continue;  // exhausted / failed objects show their reason instead
      const std::string stem = SafeFileStem(ob.name, ob.id, &taken);
      const std::string png = (fs::path(a.html) / (stem + ".png")).string();
      const std::string tmp = (fs::path(a.html) / (stem + ".tmp.png")).string();
      std::fprintf(stderr, "db report: picture %lld/%lld: %s\n", static_cast<long long>(++k),
                   static_cast<long long>(with_grasps), ob.name.c_str());
      try {
        RenderGraspsPng(gdb, ob.name, *profile, tmp, a.posed);
        if (std::rename(tmp.c_str(), png.c_str()) != 0) Fail("cannot rename '", tmp, "' to '", png, "'");
        pictures[i].file = stem + ".png";
        ++drawn;
      } catch (const Error& e) {
        // One object's picture (a moved mesh, another robot's grasps) does not cost the report.
        std::error_code ec;
        fs::remove(tmp, ec);
        pictures[i].note = std::string("no picture: ") + e.what();
        std::fprintf(stderr, "db report: warning: object '%s': no picture: %s\n", ob.name.c_str(), e.what());
      }
    }
  }
  std::string viewer_html;
  int64_t scenes = 0;
  if (profile) viewer_html = WriteViewer(gdb, report, *profile, a.html, &scenes);
  const std::string index = (fs::path(a.html) / "index.html").string();
  WriteFileAtomically(index, FormatReportHtml(report, pictures, page_note, viewer_html));
  std::cout << "wrote " << index << " (" << drawn << " pictures, " << scenes << " 3D scenes)\n";
  return 0;
}

}  // namespace

void RegisterDbReportCommand(CLI::App& app) {
  CLI::App* db = app.get_subcommand("db");
  auto a = std::make_shared<ReportArgs>();
  CLI::App* cmd = db->add_subcommand(
      "report", "Per object: grasps, attempts, yield, planning time, status and reason; library summary and epsilon "
                "histogram; --html DIR also writes a self-contained DIR/index.html with pictures");
  // No ExistingFile check on DB: GraspDb::Open names a missing or broken file in one line.
  cmd->add_option("DB", a->db, "Grasp database file")->required();
  cmd->add_option("--html", a->html, "Also write DIR/index.html (and one PNG per object with grasps) into this folder");
  cmd->add_option("--robot", a->robot, "Robot profile the grasps were planned with (needed for the pictures)");
  cmd->add_option("--posed", a->posed, "Grasps posed per picture (the best by epsilon)")
      ->check(CLI::Range(1, 16));
  cmd->callback([a] { SetAction([a] { return RunReport(*a); }); });
}

}  // namespace bigrasp::tools
