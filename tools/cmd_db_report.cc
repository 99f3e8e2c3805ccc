// bigrasp db report DB [--html DIR] [--robot PROFILE]: per object grasps, attempts, yield, times,
// final status and reason, a library summary and an epsilon histogram (tools/db_report.h); with
// --html also a static, self-contained DIR/index.html with a picture per object (docs/database.md,
// "Report").
#include <cstdio>
#include <filesystem>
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
#include "tools/render_grasps.h"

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
  const std::string index = (fs::path(a.html) / "index.html").string();
  WriteFileAtomically(index, FormatReportHtml(report, pictures, page_note));
  std::cout << "wrote " << index << " (" << drawn << " pictures)\n";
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
