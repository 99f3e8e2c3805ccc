// Hostile inputs (issue 15, part 6), as a user meets them: each must end in ONE error line
// "bigrasp: error: ..." naming the file and the problem, exit code 1, in bounded memory (the peak
// RSS of the child, from wait4, is asserted where a cap is the point) -- or, for a profile naming
// files outside its folder, one warning line and a normal run. Every input is generated here, in a
// per-process scratch folder (nothing from ../shared); docs/errors.md lists the messages.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/hash.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kRobotDir = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3";
const std::string kRobot = kRobotDir + "/armar3.json";
const std::string kVase = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/vase.obj";

// Peak RSS bounds asserted for refused inputs: far above what a refusal costs (the CLI alone is
// ~40 MB), far below what the input would cost if it were processed (a 10 M-triangle OBJ took
// 2.8 GB in `object info` and 14.8 GB before a bad_alloc in `plan`).
constexpr long kRefusalMaxRssKb = 300 * 1024;

struct CliRun {
  int exit_code = -1;
  long max_rss_kb = 0;
  std::string out, err;
};

// The scratch folder of this process and test: ctest runs test processes in parallel.
std::string Scratch() {
  const std::string dir = "/tmp/bigrasp_hostile_" + std::to_string(getpid()) + "/" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(dir);
  return dir;
}

// Removes this process's scratch folder (an 80 MB mesh among others) when the tests end.
class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all("/tmp/bigrasp_hostile_" + std::to_string(getpid())); }
};
[[maybe_unused]] ::testing::Environment* const kRemoveScratch = ::testing::AddGlobalTestEnvironment(new RemoveScratch);

// Runs the CLI (cwd inherited), with the child's peak RSS from wait4.
CliRun RunCli(const std::vector<std::string>& args) {
  const std::string dir = Scratch();
  const std::string out_path = dir + "/stdout.txt", err_path = dir + "/stderr.txt";
  rusage usage{};
  const int status = test::RunBigrasp(args, out_path, err_path, &usage);
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.max_rss_kb = usage.ru_maxrss;
  r.out = test::Slurp(out_path);
  r.err = test::Slurp(err_path);
  return r;
}

std::string Describe(const CliRun& r) {
  return "exit " + std::to_string(r.exit_code) + ", stderr: " + r.err.substr(0, 2000);
}

// One line "bigrasp: error: <...>" on stderr that contains every piece, exit code 1.
void ExpectOneErrorLine(const CliRun& r, const std::vector<std::string>& pieces) {
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_EQ(r.err.rfind("bigrasp: error: ", 0), 0u) << Describe(r);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << Describe(r);
  for (const auto& p : pieces) EXPECT_NE(r.err.find(p), std::string::npos) << "missing '" << p << "': " << Describe(r);
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

void Sql(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* msg = nullptr;
  const int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &msg);
  const std::string m = msg ? msg : "";
  sqlite3_free(msg);
  sqlite3_close(h);
  ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << m;
}

// ---- fixtures the tests share (built once per process) ----------------------------------------

// A planned database of the bundled vase (3 grasps, no arms map) and a small base map.
struct Planned {
  std::string db, base_map;
};
const Planned& PlannedVase() {
  static const Planned p = [] {
    const std::string dir = "/tmp/bigrasp_hostile_" + std::to_string(getpid()) + "/fixture";
    fs::create_directories(dir);
    Planned r{dir + "/vase.db", dir + "/base.reach"};
    CliRun c = RunCli({"plan", "--robot", kRobot, "--object", kVase, "--grasps", "3", "--db", r.db, "--threads", "2",
                    "--seed", "3", "--no-reach", "--quiet"});
    EXPECT_EQ(c.exit_code, 0) << Describe(c);
    c = RunCli({"reach", "build", "--robot", kRobot, "--chain", "base", "--samples", "5000", "--cell-size", "0.1",
             "--orientation-divisions", "2", "--threads", "1", "--seed", "1", "-o", r.base_map, "--quiet"});
    EXPECT_EQ(c.exit_code, 0) << Describe(c);
    return r;
  }();
  return p;
}

// ---- a. meshes with 10 M triangles --------------------------------------------------------------

TEST(HostileInputs, TenMillionTriangleObjIsRefusedBeforeParsing) {
  // 10 M faces over 4 vertices: 80 MB on disk, under max_bytes (512 MiB); assimp would hold ~3 GB.
  const std::string mesh = Scratch() + "/ten_million.obj";
  {
    FILE* f = std::fopen(mesh.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\n", f);
    std::string block;
    for (int i = 0; i < 10000; ++i) block += "f 1 2 3\n";
    for (int i = 0; i < 1000; ++i) std::fwrite(block.data(), 1, block.size(), f);
    ASSERT_EQ(std::fclose(f), 0);
  }
  const std::vector<std::string> pieces = {"load mesh '" + mesh + "'", "at least 10000000 triangles",
                                           "over the limit of 2000000", "--max-triangles", "decimate"};
  CliRun r = RunCli({"object", "info", mesh});
  ExpectOneErrorLine(r, pieces);
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  r = RunCli({"plan", "--robot", kRobot, "--object", mesh, "--grasps", "1", "--db", Scratch() + "/p.db", "--no-reach",
           "--quiet"});
  ExpectOneErrorLine(r, pieces);
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  fs::remove(mesh);
}

std::string BinaryStl(uint32_t header_count, uint32_t records) {
  std::string s(80, '\0');
  s.append(reinterpret_cast<const char*>(&header_count), 4);
  for (uint32_t i = 0; i < records; ++i) {
    const float x = 0.001f * static_cast<float>(i % 100), y = 0.001f * static_cast<float>(i / 100);
    const float rec[12] = {0, 0, 1, x, y, 0, x + 0.001f, y, 0, x, y + 0.001f, 0};
    s.append(reinterpret_cast<const char*>(rec), sizeof rec);
    s.append(2, '\0');
  }
  return s;
}

TEST(HostileInputs, BinaryStlHeaderMustMatchTheFileSize) {
  const std::string dir = Scratch();
  const std::string lying = dir + "/lying.stl", many = dir + "/many.stl";
  WriteFile(lying, BinaryStl(10000000, 4));  // claims 10 M, holds 4: 284 bytes
  ExpectOneErrorLine(RunCli({"object", "info", lying}),
                     {"load mesh '" + lying + "'", "binary STL header says 10000000 triangles (500000084 bytes)",
                      "the file has 284 bytes"});
  // The count of a consistent header is the cap's, exact; --max-triangles raises or lowers it.
  WriteFile(many, BinaryStl(3000, 3000));
  ExpectOneErrorLine(RunCli({"object", "info", many, "--max-triangles", "1000"}),
                     {"load mesh '" + many + "'", ": 3000 triangles, over the limit of 1000"});
  const CliRun ok = RunCli({"object", "info", many});
  EXPECT_EQ(ok.exit_code, 0) << Describe(ok);
  EXPECT_NE(ok.out.find("triangles:   3000"), std::string::npos) << ok.out;
}

TEST(HostileInputs, PlyAndOffHeadersCountBeforeParsing) {
  const std::string dir = Scratch();
  const std::string ply = dir + "/huge.ply", off = dir + "/huge.off";
  // Headers claiming 5 M faces over a body of three: refused from the header, not parsed.
  WriteFile(ply,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 5000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
            "3 0 1 2\n");
  WriteFile(off, "OFF\n# a comment\n3 5000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  for (const std::string& f : {ply, off}) {
    const CliRun r = RunCli({"object", "info", f});
    ExpectOneErrorLine(r, {"load mesh '" + f + "'", "at least 5000000 triangles, over the limit of 2000000"});
  }
  // A small OBJ with quads (2 triangles each) and the vase under a lowered cap.
  ExpectOneErrorLine(RunCli({"object", "info", kVase, "--max-triangles", "7000"}),
                     {"load mesh '" + kVase + "'", "at least 7808 triangles, over the limit of 7000"});
  EXPECT_EQ(RunCli({"object", "info", kVase, "--max-triangles", "7808"}).exit_code, 0);
}

// ---- b. coordinates of 1e30, tiny and huge mixed -----------------------------------------------

TEST(HostileInputs, HugeCoordinatesAreAWrongUnitsError) {
  const std::string dir = Scratch();
  const std::string huge = dir + "/huge.obj", mixed = dir + "/mixed.obj";
  WriteFile(huge, "v 0 0 0\nv 1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  // A 10 cm tetrahedron plus a sliver from 1e-30 to 1e30: before, Embree aborted on invalid rays.
  WriteFile(mixed,
            "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
            "v 1e-30 0 0\nv 0 1e-30 0\nv 1e30 1e30 1e30\nf 5 6 7\n");
  for (const std::string& mesh : {huge, mixed}) {
    const std::vector<std::string> pieces = {"load mesh '" + mesh + "'", "extent 1e+30", "beyond the limit of +-10000",
                                             "other units", "--scale"};
    ExpectOneErrorLine(RunCli({"object", "info", mesh}), pieces);
    ExpectOneErrorLine(RunCli({"object", "candidates", mesh}), pieces);
    const CliRun r = RunCli({"plan", "--robot", kRobot, "--object", mesh, "--grasps", "1", "--db", dir + "/p.db",
                          "--no-reach", "--quiet"});
    ExpectOneErrorLine(r, pieces);
    EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  }
}

// ---- c. NaN / inf in stored grasps ------------------------------------------------------------

TEST(HostileInputs, NonFiniteGraspValuesAreNamedNeverPrinted) {
  const Planned& p = PlannedVase();
  const std::string dir = Scratch(), db = dir + "/bad.db";
  fs::copy_file(p.db, db, fs::copy_options::overwrite_existing);
  // SQLite stores a NaN as NULL (NOT NULL refuses it), reads 1e999 as inf, keeps 'nan' as text.
  Sql(db,
      "UPDATE grasps SET epsilon = 1e999 WHERE id = 1; UPDATE grasps SET left_x = -1e999 WHERE id = 2; "
      "UPDATE grasps SET coa_qw = 'nan' WHERE id = 3;");

  CliRun r = RunCli({"db", "verify", db});
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  for (const char* line : {"grasp 1: epsilon is not a finite number", "grasp 2: left_x is not a finite number",
                           "grasp 3: coa_qw is not a finite number"}) {
    EXPECT_NE((r.out + r.err).find(line), std::string::npos) << line << "\n" << r.out << r.err;
  }
  const std::string first = "grasp 1: epsilon is inf, not a finite number (run 'bigrasp db verify " + db + "')";
  ExpectOneErrorLine(RunCli({"db", "info", db}), {"'" + db + "'", first});
  ExpectOneErrorLine(RunCli({"db", "export", db, "--format", "json"}), {"'" + db + "'", first});
  ExpectOneErrorLine(RunCli({"db", "export", db, "--format", "csv"}), {"'" + db + "'", first});
  ExpectOneErrorLine(RunCli({"query", db, "--object", "vase", "--object-pose", "0.6 0 1.0 0 0 0", "--base-map",
                          p.base_map, "--robot", kRobot}),
                     {"query '" + db + "'", first});
  ExpectOneErrorLine(RunCli({"render", "--db", db, "--robot", kRobot, "--png", dir + "/r.png"}), {"'" + db + "'", first});
  EXPECT_FALSE(fs::exists(dir + "/r.png"));

  // The other two, one at a time (each read stops at the first damaged row).
  Sql(db, "UPDATE grasps SET epsilon = 0.01 WHERE id = 1");
  ExpectOneErrorLine(RunCli({"db", "export", db, "--format", "csv"}), {"grasp 2: left_x is -inf, not a finite number"});
  Sql(db, "UPDATE grasps SET left_x = 0 WHERE id = 2");
  ExpectOneErrorLine(RunCli({"db", "export", db, "--format", "json"}),
                     {"grasp 3: coa_qw is 'nan', not a finite number"});
  ExpectOneErrorLine(RunCli({"query", db, "--object", "vase", "--object-pose", "0.6 0 1.0 0 0 0", "--base-map",
                          p.base_map, "--robot", kRobot}),
                     {"grasp 3: coa_qw is 'nan', not a finite number"});
  // A contact, a joint and the cluster extents: inside their blobs (schema 4, docs/database.md "Blob
  // layouts"), where SQLite cannot see a NaN or inf: contact 0's nx (float32 at bytes 16..19) made
  // inf (0x7F800000), joint value 0 (bytes 1..8) made NaN, cluster extent 1 (bytes 9..16) made inf.
  Sql(db, "UPDATE grasps SET coa_qw = 1, coa_qx = 0, coa_qy = 0, coa_qz = 0 WHERE id = 3; "
          "UPDATE grasps SET contacts = CAST(substr(contacts, 1, 15) || X'0000807F' || substr(contacts, 20) AS BLOB) WHERE id = 2");
  ExpectOneErrorLine(RunCli({"db", "export", db, "--format", "json"}), {"grasp 2: contact nx is inf, not a finite number"});
  CliRun v = RunCli({"db", "verify", db});
  EXPECT_EQ(v.exit_code, 1) << Describe(v);
  EXPECT_NE((v.out + v.err).find("grasp 2: contact 0: non-finite point or normal"), std::string::npos) << v.out << v.err;
  Sql(db, "UPDATE grasps SET contacts = CAST(substr(contacts, 1, 15) || X'00000000' || substr(contacts, 20) AS BLOB) WHERE id = 2; "
          "UPDATE grasps SET joints = CAST(X'000000000000F87F' || substr(joints, 9) AS BLOB) WHERE id = 2");
  ExpectOneErrorLine(RunCli({"db", "export", db, "--format", "csv"}), {"grasp 2: joint '", "' is nan, not a finite number"});
  v = RunCli({"db", "verify", db});
  EXPECT_EQ(v.exit_code, 1) << Describe(v);
  EXPECT_NE((v.out + v.err).find("' is not a finite number (nan)"), std::string::npos) << v.out << v.err;
  Sql(db, "UPDATE grasps SET joints = (SELECT joints FROM grasps WHERE id = 1) WHERE id = 2; "
          "UPDATE grasps SET cluster_extents = CAST(substr(cluster_extents, 1, 8) || X'000000000000F07F' || "
          "substr(cluster_extents, 17) AS BLOB) WHERE id = 1");
  ExpectOneErrorLine(RunCli({"query", db, "--object", "vase", "--object-pose", "0.6 0 1.0 0 0 0", "--base-map",
                          p.base_map, "--robot", kRobot}),
                     {"grasp 1: cluster_extents entry 1 is not a finite number"});
}

// ---- d. URDFs: loops, 10,000 links, inverted limits --------------------------------------------

std::string Link(const std::string& n) { return "<link name=\"" + n + "\"/>\n"; }
std::string Joint(const std::string& n, const std::string& parent, const std::string& child, double lo = -1,
                  double hi = 1) {
  return "<joint name=\"" + n + "\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"0 0 1\"/><limit lower=\"" + std::to_string(lo) + "\" upper=\"" +
         std::to_string(hi) + "\" effort=\"1\" velocity=\"1\"/></joint>\n";
}
std::string Robot(const std::string& body) { return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n" + body + "</robot>\n"; }

TEST(HostileInputs, UrdfLoopsAndInvertedLimitsNameTheJoint) {
  const std::string dir = Scratch();
  const std::string two = dir + "/two_parents.urdf", loop = dir + "/loop.urdf", limits = dir + "/limits.urdf";
  // b has parents a (j1) and c (j3); in loop.urdf c is b's own child: urdfdom's tree then had a
  // cycle and the model builder recursed until the stack overflowed (SIGSEGV).
  WriteFile(two, Robot(Link("a") + Link("b") + Link("c") + Joint("j1", "a", "b") + Joint("j2", "a", "c") +
                       Joint("j3", "c", "b")));
  WriteFile(loop, Robot(Link("a") + Link("b") + Link("c") + Joint("j1", "a", "b") + Joint("j2", "b", "c") +
                        Joint("j3", "c", "b")));
  WriteFile(limits, Robot(Link("a") + Link("b") + Joint("bad_joint", "a", "b", 1, -1)));
  for (const std::string& urdf : {two, loop}) {
    ExpectOneErrorLine(RunCli({"robot", "init", urdf, "-o", dir + "/p.json"}),
                       {"load urdf '" + urdf + "'", "link 'b' is the child of two joints, 'j1' and 'j3'",
                        "kinematic loop"});
  }
  ExpectOneErrorLine(RunCli({"robot", "init", limits, "-o", dir + "/p.json"}),
                     {"load urdf '" + limits + "'", "joint 'bad_joint' has lower limit 1 > upper limit -1"});
}

TEST(HostileInputs, TenThousandLinkUrdfsLoadInBoundedTimeAndMemory) {
  const std::string dir = Scratch();
  const std::string chain = dir + "/chain.urdf", star = dir + "/star.urdf";
  constexpr int kLinks = 10000;
  std::string chain_body, star_body;
  for (int i = 0; i < kLinks; ++i) chain_body += Link("l" + std::to_string(i));
  star_body = chain_body;
  for (int i = 1; i < kLinks; ++i) {
    chain_body += Joint("j" + std::to_string(i), "l" + std::to_string(i - 1), "l" + std::to_string(i));
    star_body += Joint("j" + std::to_string(i), "l0", "l" + std::to_string(i));
  }
  WriteFile(chain, Robot(chain_body));
  WriteFile(star, Robot(star_body));
  // The chain overflowed the stack of the recursive model builder (SIGSEGV); now it loads and robot
  // init finds no arms. The star's message listed all 9999 leaf chains (900 KB on one line).
  CliRun r = RunCli({"robot", "init", chain, "-o", dir + "/p.json"});
  ExpectOneErrorLine(r, {"robot init '" + chain + "'", "found 0 arm candidates"});
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  r = RunCli({"robot", "init", star, "-o", dir + "/p.json"});
  ExpectOneErrorLine(r, {"robot init '" + star + "'", "found 0 arm candidates", "... and 9987 more"});
  EXPECT_LT(r.err.size(), 4000u);
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);

  // The bundled robot with a 10,000-joint chain spliced in front of its left arm: the profile is
  // refused (before, plan ran its IK on a 10014-DoF chain for hours); with 10,000 extra leaf links
  // on the base it loads and works.
  std::string urdf = test::Slurp(kRobotDir + "/armar3.urdf");
  const std::string joint_in = "<parent link=\"Center_of_Arms\"/><child link=\"Left_Arm_Base\"/>";
  ASSERT_NE(urdf.find(joint_in), std::string::npos);
  std::string long_urdf = urdf, star_urdf = urdf, extra_chain, extra_star;
  long_urdf.replace(long_urdf.find(joint_in), joint_in.size(),
                    "<parent link=\"Center_of_Arms\"/><child link=\"x0\"/>");
  for (int i = 0; i < kLinks; ++i) {
    extra_chain += Link("x" + std::to_string(i));
    if (i > 0) extra_chain += Joint("xj" + std::to_string(i), "x" + std::to_string(i - 1), "x" + std::to_string(i));
    extra_star += Link("s" + std::to_string(i)) + "<joint name=\"sj" + std::to_string(i) +
                  "\" type=\"fixed\"><parent link=\"Armar3_Base\"/><child link=\"s" + std::to_string(i) +
                  "\"/></joint>\n";
  }
  extra_chain += Joint("xj_last", "x" + std::to_string(kLinks - 1), "Left_Arm_Base");
  long_urdf.replace(long_urdf.rfind("</robot>"), 8, extra_chain + "</robot>");
  star_urdf.replace(star_urdf.rfind("</robot>"), 8, extra_star + "</robot>");
  WriteFile(dir + "/long.urdf", long_urdf);
  WriteFile(dir + "/star_robot.urdf", star_urdf);
  nlohmann::json profile = nlohmann::json::parse(test::Slurp(kRobot));
  profile.erase("srdf");
  profile["urdf"] = "long.urdf";
  WriteFile(dir + "/long.json", profile.dump(1));
  profile["urdf"] = "star_robot.urdf";
  WriteFile(dir + "/star.json", profile.dump(1));
  r = RunCli({"robot", "info", dir + "/long.json"});
  ExpectOneErrorLine(r, {"load profile '" + dir + "/long.json'", "arm 'left'", "has 10007 DoF; at most 32"});
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  r = RunCli({"robot", "info", dir + "/star.json"});
  EXPECT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("arms chain 14 DoF"), std::string::npos) << r.out;
}

// ---- e. a profile naming files outside its folder ------------------------------------------------

TEST(HostileInputs, ProfileFilesOutsideItsFolderAreResolvedThereAndReported) {
  const std::string dir = fs::canonical(Scratch()).string();
  fs::create_directories(dir + "/robot");
  fs::create_directories(dir + "/profiles");
  fs::create_directories(dir + "/elsewhere/deep");  // the cwd: '../robot' from here does not exist
  for (const char* f : {"armar3.urdf", "armar3.srdf"}) {
    fs::copy_file(kRobotDir + "/" + f, dir + "/robot/" + f, fs::copy_options::overwrite_existing);
  }
  nlohmann::json profile = nlohmann::json::parse(test::Slurp(kRobot));
  profile["urdf"] = "../robot/armar3.urdf";
  profile["srdf"] = "../robot/armar3.srdf";
  const std::string path = dir + "/profiles/armar3.json";
  WriteFile(path, profile.dump(1));
  const std::string urdf_line = "bigrasp: warning: profile '" + path + "': urdf '" + dir +
                                "/robot/armar3.urdf' is outside the profile's folder '" + dir + "/profiles'\n";
  const std::string srdf_line = "bigrasp: warning: profile '" + path + "': srdf '" + dir +
                                "/robot/armar3.srdf' is outside the profile's folder '" + dir + "/profiles'\n";
  const fs::path cwd = fs::current_path();
  fs::current_path(dir + "/elsewhere/deep");
  const CliRun info = RunCli({"robot", "info", path});
  const CliRun check = RunCli({"robot", "check", path, "--samples", "100"});
  const CliRun plan = RunCli({"plan", "--robot", path, "--object", kVase, "--grasps", "1", "--db", dir + "/p.db",
                           "--no-reach", "--quiet", "--threads", "2"});
  fs::current_path(cwd);
  EXPECT_EQ(info.exit_code, 0) << Describe(info);
  EXPECT_EQ(info.err, urdf_line + srdf_line);
  EXPECT_EQ(check.err.find(urdf_line + srdf_line), 0u) << check.err;
  EXPECT_EQ(plan.exit_code, 0) << Describe(plan);
  EXPECT_EQ(plan.err.find(urdf_line + srdf_line), 0u) << plan.err;
  // The bundled profile, everything beside it: no warning.
  const CliRun bundled = RunCli({"robot", "info", kRobot});
  EXPECT_EQ(bundled.exit_code, 0);
  EXPECT_EQ(bundled.err, "");
}

// ---- f. reachability map files: empty, truncated, forged header -----------------------------------

TEST(HostileInputs, DamagedReachMapsNameTheFile) {
  const std::string map = PlannedVase().base_map, dir = Scratch();
  const std::string bytes = test::Slurp(map);
  ASSERT_GT(bytes.size(), 200u);
  uint32_t header_bytes = 0;
  std::memcpy(&header_bytes, bytes.data() + 12, 4);
  const size_t payload_mid = 16 + header_bytes + (bytes.size() - 64 - 16 - header_bytes) / 2;
  struct Case {
    std::string name, bytes, message;
  };
  const std::vector<Case> cases = {
      {"empty", "", "not a bigrasp reach map (bad magic; 0 bytes)"},
      {"magic_only", bytes.substr(0, 10), "not a bigrasp reach map (bad magic; 10 bytes)"},
      {"in_header", bytes.substr(0, 16 + header_bytes / 2), "truncated ("},
      {"mid_payload", bytes.substr(0, payload_mid), "truncated ("},
      {"last_byte", bytes.substr(0, bytes.size() - 1),
       "truncated (" + std::to_string(bytes.size() - 1) + " bytes; the header says " + std::to_string(bytes.size())},
  };
  for (const Case& c : cases) {
    const std::string f = dir + "/" + c.name + ".reach";
    WriteFile(f, c.bytes);
    const CliRun r = RunCli({"reach", "info", f});
    ExpectOneErrorLine(r, {"load reach map '" + f + "'", c.message});
  }
  // Forged headers with a valid checksum (anyone can recompute it): huge dimensions, a huge raw size.
  const nlohmann::json header = nlohmann::json::parse(bytes.substr(16, header_bytes));
  const std::string payload = bytes.substr(16 + header_bytes, bytes.size() - 64 - 16 - header_bytes);
  auto forge = [&](const nlohmann::json& h, const std::string& name) {
    const std::string text = h.dump(1);
    std::string file = bytes.substr(0, 12);
    const uint32_t n = static_cast<uint32_t>(text.size());
    file.append(reinterpret_cast<const char*>(&n), 4);
    file += text + payload;
    file += Sha256Hex(file);
    const std::string f = dir + "/" + name + ".reach";
    WriteFile(f, file);
    return f;
  };
  nlohmann::json huge_grid = header;
  huge_grid["grid"]["cell_size"] = 1e-9;
  std::string f = forge(huge_grid, "huge_grid");
  CliRun r = RunCli({"reach", "info", f});
  ExpectOneErrorLine(r, {"load reach map '" + f + "'"});
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  nlohmann::json huge_raw = header;
  huge_raw["payload_raw_bytes"] = uint64_t{100} << 30;
  huge_raw["num_cells"] = uint64_t{10} << 30;
  f = forge(huge_raw, "huge_raw");
  r = RunCli({"reach", "info", f});
  ExpectOneErrorLine(r, {"load reach map '" + f + "'", "corrupted header"});
  EXPECT_LT(r.max_rss_kb, kRefusalMaxRssKb);
  // The same refusal where a command uses the map.
  r = RunCli({"query", PlannedVase().db, "--object", "vase", "--object-pose", "0.6 0 1.0 0 0 0", "--base-map",
           dir + "/mid_payload.reach", "--robot", kRobot});
  ExpectOneErrorLine(r, {"load reach map '" + dir + "/mid_payload.reach'", "truncated ("});
}

// ---- g. a database from a newer schema version ------------------------------------------------

struct FileState {
  std::string bytes;
  timespec mtime{};
};
FileState StateOf(const std::string& path) {
  FileState s;
  s.bytes = test::Slurp(path);
  struct stat st{};
  stat(path.c_str(), &st);
  s.mtime = st.st_mtim;
  return s;
}

TEST(HostileInputs, NewerSchemaIsRefusedByEveryCommandAndLeftAsItIs) {
  const Planned& p = PlannedVase();
  const std::string dir = Scratch(), db = dir + "/newer.db";
  fs::copy_file(p.db, db, fs::copy_options::overwrite_existing);
  Sql(db, "PRAGMA user_version = 8");
  const FileState before = StateOf(db);
  const std::string line = "database '" + db + "' has schema version 8, newer than this bigrasp's 7; use a newer bigrasp";
  const std::vector<std::vector<std::string>> commands = {
      {"db", "info", db},
      {"db", "verify", db},
      {"db", "export", db, "--format", "json"},
      {"db", "migrate", db},
      {"db", "digest", db},
      {"db", "report", db},
      {"db", "merge", dir + "/merged.db", p.db, db},
      {"query", db, "--object", "vase", "--object-pose", "0.6 0 1.0 0 0 0", "--base-map", p.base_map, "--robot",
       kRobot},
      {"render", "--db", db, "--robot", kRobot, "--png", dir + "/r.png"},
      {"plan", "--robot", kRobot, "--object", kVase, "--grasps", "3", "--db", db, "--threads", "2", "--seed", "3",
       "--no-reach", "--quiet"},
  };
  for (const auto& args : commands) {
    const CliRun r = RunCli(args);
    ExpectOneErrorLine(r, {line});
    const FileState after = StateOf(db);
    EXPECT_EQ(after.bytes == before.bytes, true) << args[0] << " " << args[1] << " changed the file";
    EXPECT_EQ(after.mtime.tv_sec, before.mtime.tv_sec) << args[1];
    EXPECT_EQ(after.mtime.tv_nsec, before.mtime.tv_nsec) << args[1];
  }
  EXPECT_FALSE(fs::exists(dir + "/merged.db"));
}

}  // namespace
}  // namespace bigrasp
