// `bigrasp db report` (tools/db_report.h, tools/cmd_db_report.cc): the numbers equal the database's,
// text from the database is escaped in the HTML, the page is self-contained and a headless
// Chromium renders it to a non-blank screenshot; bad input costs one error line.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "render/image.h"
#include "tools/db_report.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kBox = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";
// An object name with every character HTML needs escaped (and that is no safe file name).
const std::string kHostile = "a<b&\"c";

using test::RunBigrasp;
using test::Slurp;

int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1000 - WTERMSIG(status); }

// A fresh folder per test (ctest runs each test in its own process, maybe in parallel).
std::string Dir() {
  const std::string d = std::string(BIGRASP_BINARY_DIR) + "/test_db_report/" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name();
  static std::set<std::string> made;
  if (made.insert(d).second) {
    fs::remove_all(d);
    fs::create_directories(d);
  }
  return d;
}

// A small real library: the box twice (once under the hostile name), a broken mesh (failed) and a
// 2 m sphere no hand can grasp (exhausted: 0 candidates). 3 grasps per object.
std::string PlanLibrary() {
  const std::string lib = Dir() + "/library", db = Dir() + "/library.db";
  fs::create_directories(lib);
  fs::copy_file(kBox, lib + "/box.obj", fs::copy_options::overwrite_existing);
  fs::copy_file(kBox, lib + "/" + kHostile + ".obj", fs::copy_options::overwrite_existing);
  std::ofstream(lib + "/broken.obj") << "this is not a mesh\nf 1 2 3\n";
  WriteObj(MakeSphere(1.0, 3), lib + "/sphere.obj");
  const int st = RunBigrasp({"plan", "--robot", kRobot, "--objects", lib, "--grasps", "3", "--db", db, "--threads",
                             "2", "--seed", "4", "--no-reach", "--medial-samples", "6000", "--quiet"},
                            Dir() + "/plan.out", Dir() + "/plan.err");
  EXPECT_EQ(ExitCode(st), 0) << Slurp(Dir() + "/plan.err");
  return db;
}

struct CliRun {
  int code = 0;
  std::string out, err;
};
CliRun Report(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"db", "report"};
  all.insert(all.end(), args.begin(), args.end());
  const std::string out = Dir() + "/report.out", err = Dir() + "/report.err";
  const int st = RunBigrasp(all, out, err);
  return CliRun{ExitCode(st), Slurp(out), Slurp(err)};
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < text.size()) {
    const size_t nl = text.find('\n', start);
    out.push_back(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  return out;
}

TEST(DbReport, TextNumbersEqualTheDatabase) {
  const std::string db = PlanLibrary();
  const CliRun r = Report({db});
  ASSERT_EQ(r.code, 0) << r.err;
  db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
  const tools::LibraryReport rep = tools::BuildLibraryReport(gdb);
  ASSERT_EQ(rep.objects.size(), 4u);
  std::map<std::string, const tools::ObjectReport*> by_name;
  for (const auto& ob : rep.objects) by_name[ob.name] = &ob;
  ASSERT_EQ(by_name.count("box"), 1u);
  ASSERT_EQ(by_name.count(kHostile), 1u);
  EXPECT_EQ(by_name["box"]->status, db::ObjectStatus::kDone);
  EXPECT_EQ(by_name["broken"]->status, db::ObjectStatus::kFailed);
  EXPECT_EQ(by_name["sphere"]->status, db::ObjectStatus::kExhausted);
  EXPECT_FALSE(by_name["broken"]->reason.empty());
  EXPECT_FALSE(by_name["sphere"]->reason.empty());

  int64_t total_grasps = 0, total_attempts = 0;
  for (const auto& ob : rep.objects) {
    SCOPED_TRACE(ob.name);
    db::GraspFilter f;
    f.object_id = ob.id;
    EXPECT_EQ(ob.grasps, gdb.CountGrasps(f));
    EXPECT_EQ(ob.epsilon.Total(), ob.grasps);
    int64_t attempts = 0;
    double t = 0;
    for (const auto& run : gdb.ListRuns())
      for (const auto& st : gdb.ReadRunStats(run.id))
        if (st.object_id == ob.id) {
          attempts += st.attempts;
          t += st.planning_time_s;
        }
    EXPECT_EQ(ob.attempts, attempts);
    EXPECT_DOUBLE_EQ(ob.planning_time_s, t);
    if (attempts > 0) {
      EXPECT_DOUBLE_EQ(ob.Yield(), static_cast<double>(ob.grasps) / static_cast<double>(attempts));
    } else {
      EXPECT_TRUE(std::isnan(ob.Yield()));
    }
    total_grasps += ob.grasps;
    total_attempts += ob.attempts;
  }
  EXPECT_EQ(by_name["box"]->grasps, 3);
  EXPECT_TRUE(by_name["box"]->wall_time_s.has_value());  // plan writes extra.wall_time_s
  EXPECT_EQ(rep.grasps, gdb.CountGrasps());
  EXPECT_EQ(rep.grasps, total_grasps);
  EXPECT_EQ(rep.attempts, total_attempts);
  EXPECT_EQ(rep.epsilon.Total(), rep.grasps);

  // The printed text is FormatReportText of the same numbers; spot-check what a reader looks at.
  EXPECT_EQ(r.out, tools::FormatReportText(rep));
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_GE(lines.size(), 6u);
  EXPECT_NE(lines[0].find("4 objects (2 done, 1 failed, 1 exhausted)"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find(std::to_string(rep.grasps) + " grasps in " + std::to_string(rep.attempts) + " attempts"),
            std::string::npos)
      << lines[0];
  char yield[32];
  std::snprintf(yield, sizeof(yield), "%.1f %%", 100.0 * rep.grasps / rep.attempts);
  EXPECT_NE(lines[0].find(std::string("(yield ") + yield + ")"), std::string::npos) << lines[0];
  bool box_row = false, sphere_row = false;
  for (const std::string& l : lines) {
    if (l.rfind("box ", 0) == 0) {
      box_row = true;
      EXPECT_NE(l.find(" done "), std::string::npos) << l;
      std::snprintf(yield, sizeof(yield), "%.1f %%", 100.0 * by_name["box"]->Yield());
      EXPECT_NE(l.find(yield), std::string::npos) << l;
    }
    if (l.rfind("sphere ", 0) == 0) {
      sphere_row = true;
      EXPECT_NE(l.find(" exhausted "), std::string::npos) << l;
      EXPECT_NE(l.find(by_name["sphere"]->reason), std::string::npos) << l;
    }
  }
  EXPECT_TRUE(box_row && sphere_row) << r.out;
  EXPECT_NE(r.out.find("epsilon of all " + std::to_string(rep.grasps) + " grasps:"), std::string::npos);
}

TEST(DbReport, HtmlEscapesTextFromTheDatabase) {
  const std::string db = Dir() + "/hostile.db";
  {
    db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kCreate);
    db::ObjectRecord o;
    o.name = kHostile;
    o.mesh_path = "/nonexistent/x.obj";
    o.mesh_sha256 = "00";
    const int64_t id = gdb.UpsertObject(o);
    gdb.SetObjectStatus(id, db::ObjectStatus::kFailed, "load mesh '<script>alert(1)</script>': 'x' & \"y\"");
  }
  EXPECT_EQ(tools::EscapeHtml(kHostile), "a&lt;b&amp;&quot;c");
  EXPECT_EQ(tools::EscapeHtml("it's\n"), "it&#39;s&#xFFFD;");

  const std::string html_dir = Dir() + "/html";
  const CliRun r = Report({db, "--html", html_dir});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = Slurp(html_dir + "/index.html");
  ASSERT_FALSE(html.empty());
  EXPECT_NE(html.find("a&lt;b&amp;&quot;c"), std::string::npos);
  EXPECT_EQ(html.find(kHostile), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("pictures need --robot"), std::string::npos);  // no --robot given
  EXPECT_FALSE(fs::exists(html_dir + "/index.html.tmp"));

  // File names from object names: safe characters only, unique, never hidden.
  std::vector<std::string> taken;
  EXPECT_EQ(tools::SafeFileStem(kHostile, 7, &taken), "a_b__c");
  EXPECT_EQ(tools::SafeFileStem("a>b'\"c", 8, &taken), "a_b__c-8");
  EXPECT_EQ(tools::SafeFileStem("../../etc", 9, &taken), "object.._.._etc");
  EXPECT_EQ(tools::SafeFileStem("", 10, &taken), "object");
}

TEST(DbReport, BadInputGivesOneErrorLine) {
  const CliRun missing = Report({Dir() + "/missing.db"});
  EXPECT_NE(missing.code, 0);
  EXPECT_EQ(Lines(missing.err).size(), 1u) << missing.err;
  EXPECT_NE(missing.err.find("missing.db"), std::string::npos) << missing.err;

  const std::string junk = Dir() + "/junk.db";
  std::ofstream(junk) << std::string(4096, 'x');
  const CliRun corrupt = Report({junk});
  EXPECT_NE(corrupt.code, 0);
  EXPECT_EQ(Lines(corrupt.err).size(), 1u) << corrupt.err;
  EXPECT_NE(corrupt.err.find("not a database"), std::string::npos) << corrupt.err;

  const std::string db = Dir() + "/empty.db";
  db::GraspDb::Open(db, db::OpenMode::kCreate);
  const std::string file = Dir() + "/a_file";
  std::ofstream(file) << "x";
  const CliRun unwritable = Report({db, "--html", file + "/sub"});  // below a regular file
  EXPECT_NE(unwritable.code, 0);
  EXPECT_EQ(Lines(unwritable.err).size(), 1u) << unwritable.err;
  EXPECT_NE(unwritable.err.find("db report: cannot create the HTML folder"), std::string::npos) << unwritable.err;
  EXPECT_TRUE(unwritable.out.empty()) << unwritable.out;
}

// Whether `prog` is on PATH.
bool OnPath(const std::string& prog) { return std::system(("command -v " + prog + " >/dev/null 2>&1").c_str()) == 0; }

TEST(DbReport, HtmlIsSelfContainedAndChromiumRendersIt) {
  ASSERT_TRUE(OnPath("chromium")) << "chromium is not installed: scripts/setup.sh installs it (apt-get install "
                                     "chromium); this test takes a headless screenshot of the db report page";
  const std::string db = PlanLibrary();
  const std::string dir = Dir() + "/html";
  const CliRun r = Report({db, "--html", dir, "--robot", kRobot});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + dir + "/index.html (2 pictures, 2 3D scenes)"), std::string::npos) << r.out;
  const std::string html = Slurp(dir + "/index.html");
  ASSERT_FALSE(html.empty());
  for (const char* name : {"box", "broken", "sphere"}) EXPECT_NE(html.find(std::string(">") + name + "<"), std::string::npos) << name;
  EXPECT_NE(html.find(">a&lt;b&amp;&quot;c<"), std::string::npos);
  for (const char* status : {">done<", ">failed<", ">exhausted<"}) EXPECT_NE(html.find(status), std::string::npos) << status;
  // Self-contained: no network reference of any kind, every picture and script a file in the folder
  // (the 3D view: three.js, its loader and controls, the viewer, one scene per object with grasps).
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("//cdn"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  const std::regex src_re("src=\"([^\"]*)\"");
  int pictures = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src_re); it != std::sregex_iterator(); ++it) {
    const std::string src = (*it)[1];
    EXPECT_EQ(src.find('/'), std::string::npos) << src;
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + src)) << src;
    pictures += src.size() > 4 && src.substr(src.size() - 4) == ".png";
  }
  EXPECT_EQ(pictures, 2);  // box and the hostile-named box; failed / exhausted objects have none
  for (const char* script : {"three.min.js", "GLTFLoader.js", "OrbitControls.js", "report_viewer.js"})
    EXPECT_NE(html.find(std::string("<script src=\"") + script + "\">"), std::string::npos) << script;
  EXPECT_TRUE(fs::is_regular_file(dir + "/box_3d.glb.js"));  // loaded by the viewer when picked
  EXPECT_TRUE(fs::is_regular_file(dir + "/a_b__c.png"));
  size_t svgs = 0;
  for (size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 3u);  // the library's histogram and one per object with grasps
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();

  // Root needs --no-sandbox; a profile folder of its own keeps parallel runs apart.
  const std::string shot = dir + "/shot.png";
  const std::string cmd = "timeout 60 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
                          "--user-data-dir=" + Dir() + "/chromium-profile --screenshot=" + shot +
                          " --window-size=1280,1600 file://" + dir + "/index.html >" + Dir() + "/chromium.log 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_EQ(rc, 0) << cmd << "\n" << Slurp(Dir() + "/chromium.log");
  ASSERT_TRUE(fs::is_regular_file(shot)) << Slurp(Dir() + "/chromium.log");
  const render::Image img = render::ReadPng(shot);
  EXPECT_EQ(img.width, 1280);
  EXPECT_EQ(img.height, 1600);
  // Not blank: the background is the most frequent colour; the table, bars and pictures must
  // cover a good part of the page in several colours (status badges, bars, rendered robot).
  std::map<uint32_t, int64_t> colours;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3)
    ++colours[(uint32_t{img.rgb[i]} << 16) | (uint32_t{img.rgb[i + 1]} << 8) | img.rgb[i + 2]];
  uint32_t bg = 0;
  int64_t bg_n = -1;
  for (const auto& [c, n] : colours)
    if (n > bg_n) bg = c, bg_n = n;
  int64_t differ = 0;
  std::set<uint32_t> coarse;  // 4 bits per channel: "distinct" beyond anti-aliasing noise
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    const int d = std::abs(img.rgb[i] - static_cast<int>(bg >> 16)) + std::abs(img.rgb[i + 1] - static_cast<int>((bg >> 8) & 255)) +
                  std::abs(img.rgb[i + 2] - static_cast<int>(bg & 255));
    if (d > 48) ++differ;
    coarse.insert((uint32_t{img.rgb[i]} >> 4 << 8) | (uint32_t{img.rgb[i + 1]} >> 4 << 4) | (img.rgb[i + 2] >> 4));
  }
  const double fraction = static_cast<double>(differ) / (static_cast<double>(img.width) * img.height);
  EXPECT_GE(fraction, 0.01) << "screenshot " << shot << " is nearly blank";
  EXPECT_GE(coarse.size(), 12u) << "screenshot " << shot << " has few colours";
  std::printf("screenshot %s: %.1f %% of pixels differ from the background, %zu coarse colours\n", shot.c_str(),
              100 * fraction, coarse.size());
}

}  // namespace
}  // namespace bigrasp
