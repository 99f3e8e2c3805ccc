// fuzz_make_seeds OUT_DIR [SHARED_DATA_DIR]: writes the seed corpora of the libFuzzer harnesses into
// OUT_DIR/{mesh,robot,reach_map,grasp_db}/, in the input layout each harness expects (see the
// comment at the top of tests/fuzz/fuzz_*.cc). Sources: meshes, robots, reachability maps and grasp
// databases the project generates itself (primitives, the generated test robots, a toy-sampler map,
// a seeded database), the bundled ARMAR-III robot (data/robots/armar3), the hand-written text seeds
// of tests/fuzz/seeds/, the reproducers of fixed findings (tests/data/fuzz_regressions/<harness>/,
// stored as the files the CLI reads: mesh files, robot folders with robot.urdf + robot.json
// [+ robot.srdf], whole reach maps, databases; so every run re-checks them first), and, when
// SHARED_DATA_DIR exists, its meshes and URDFs read in place (the copies live in the build folder
// only). Every seed is cut to the harness's -max_len.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "db/db_test_util.h"
#include "db/grasp_db.h"
#include "data/test_robots.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "reach/reach_map.h"

namespace fs = std::filesystem;

namespace {

// Must match the -max_len values of scripts/fuzz.sh.
constexpr size_t kMaxLenMesh = 65536, kMaxLenRobot = 196608, kMaxLenReach = 65536, kMaxLenDb = 262144;
constexpr char kRobotSeparator[] = "\n@@@@\n";  // fuzz_robot.cc
constexpr const char* kMeshExtensions[] = {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb"};  // fuzz_mesh.cc

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bigrasp::Fail("fuzz_make_seeds: cannot read '", path.string(), "'");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int g_written = 0;
void WriteSeed(const fs::path& dir, const std::string& name, std::string bytes, size_t max_len) {
  if (bytes.size() > max_len) bytes.resize(max_len);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) bigrasp::Fail("fuzz_make_seeds: cannot write '", (dir / name).string(), "'");
  ++g_written;
}

// The mesh harness's layout: one byte naming the extension, then the file.
void MeshSeed(const fs::path& dir, const std::string& name, const std::string& ext, const std::string& content) {
  for (size_t i = 0; i < sizeof(kMeshExtensions) / sizeof(kMeshExtensions[0]); ++i) {
    if (ext == kMeshExtensions[i]) {
      WriteSeed(dir, name, std::string(1, static_cast<char>(i)) + content, kMaxLenMesh);
      return;
    }
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

// A binary glTF (GLB) with one triangle mesh: positions (float32) and uint16 indices.
std::string MakeGlb(const bigrasp::TriangleMesh& mesh) {
  std::string bin;
  auto put = [&bin](const void* p, size_t n) { bin.append(static_cast<const char*>(p), n); };
  for (const auto& v : mesh.vertices) {
    const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    put(f, sizeof f);
  }
  const size_t vbytes = bin.size();
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const uint16_t i = static_cast<uint16_t>(t[k]);
      put(&i, 2);
    }
  }
  const size_t ibytes = bin.size() - vbytes;
  while (bin.size() % 4) bin.push_back('\0');
  const auto lo = mesh.Bounds().min(), hi = mesh.Bounds().max();
  std::ostringstream j;
  j << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
    << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"buffers":[{"byteLength":)"
    << bin.size() << R"(}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" << vbytes
    << R"(},{"buffer":0,"byteOffset":)" << vbytes << R"(,"byteLength":)" << ibytes
    << R"(}],"accessors":[{"bufferView":0,"componentType":5126,"count":)" << mesh.vertices.size()
    << R"(,"type":"VEC3","min":[)" << lo.x() << "," << lo.y() << "," << lo.z() << "],\"max\":[" << hi.x() << ","
    << hi.y() << "," << hi.z() << R"(]},{"bufferView":1,"componentType":5123,"count":)" << 3 * mesh.triangles.size()
    << R"(,"type":"SCALAR"}]})";
  std::string json = j.str();
  while (json.size() % 4) json.push_back(' ');
  std::string glb;
  auto u32 = [&glb](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  glb += "glTF";
  u32(2);
  u32(static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  u32(static_cast<uint32_t>(json.size()));
  glb += "JSON";
  glb += json;
  u32(static_cast<uint32_t>(bin.size()));
  glb += std::string("BIN\0", 4);
  glb += bin;
  return glb;
}

void MeshSeeds(const fs::path& out, const fs::path& source_dir, const fs::path& shared) {
  const fs::path dir = out / "mesh";
  const fs::path scratch = out / "scratch";
  // Generated primitives, written by the project's own writers (OBJ, binary STL) and as GLB.
  const std::vector<std::pair<std::string, bigrasp::TriangleMesh>> prims = {
      {"box", bigrasp::MakeBox(bigrasp::Vec3(0.1, 0.2, 0.3))},
      {"cylinder", bigrasp::MakeCylinder(0.05, 0.2, 12)},
      {"sphere", bigrasp::MakeSphere(0.1, 1)},
      {"torus", bigrasp::MakeTorus(0.1, 0.03, 12, 6)},
  };
  for (const auto& [name, mesh] : prims) {
    bigrasp::WriteObj(mesh, (scratch / (name + ".obj")).string());
    bigrasp::WriteStl(mesh, (scratch / (name + ".stl")).string());
    MeshSeed(dir, "gen_" + name + "_obj", ".obj", ReadFile(scratch / (name + ".obj")));
    MeshSeed(dir, "gen_" + name + "_stl", ".stl", ReadFile(scratch / (name + ".stl")));
    MeshSeed(dir, "gen_" + name + "_glb", ".glb", MakeGlb(mesh));
  }
  // Hand-written text seeds, one per format.
  for (const auto& e : fs::directory_iterator(source_dir / "tests/fuzz/seeds")) {
    const std::string ext = e.path().extension().string();
    MeshSeed(dir, "seed_" + e.path().filename().string(), ext, ReadFile(e.path()));
  }
  // Reproducers of fixed findings.
  const fs::path regressions = source_dir / "tests/data/fuzz_regressions/mesh";
  if (fs::is_directory(regressions)) {
    for (const auto& e : fs::directory_iterator(regressions)) {
      MeshSeed(dir, "regression_" + e.path().filename().string(), e.path().extension().string(), ReadFile(e.path()));
    }
  }
  // Third-party meshes, read in place (cut to -max_len: the parsers see a truncated file).
  if (fs::is_directory(shared / "objects")) {
    for (const auto& e : fs::directory_iterator(shared / "objects")) {
      if (!e.is_regular_file()) continue;
      MeshSeed(dir, "shared_" + e.path().filename().string(), e.path().extension().string(), ReadFile(e.path()));
    }
  }
}

void RobotSeeds(const fs::path& out, const fs::path& source_dir, const fs::path& shared) {
  const fs::path dir = out / "robot";
  const std::string sep = kRobotSeparator;
  // The bundled robot: URDF, profile (naming the harness's file names) and SRDF.
  const fs::path armar = source_dir / "data/robots/armar3";
  std::string profile = ReadFile(armar / "armar3.json");
  profile = Replace(Replace(profile, "\"armar3.urdf\"", "\"robot.urdf\""), "\"armar3.srdf\"", "\"robot.srdf\"");
  const std::string urdf = ReadFile(armar / "armar3.urdf");
  WriteSeed(dir, "armar3_srdf", urdf + sep + profile + sep + ReadFile(armar / "armar3.srdf"), kMaxLenRobot);
  WriteSeed(dir, "armar3", urdf + sep + Replace(profile, "\"srdf\": \"robot.srdf\",", ""), kMaxLenRobot);
  // The generated test robots (tests/data/test_robots.h): mimic-coupled hands, rigid coupling.
  const fs::path scratch = out / "scratch";
  for (const auto& [hand, rigid] : {std::pair{bigrasp::testing::TestHand::kUnderactuated3, false},
                                    std::pair{bigrasp::testing::TestHand::kParallelJaw, false},
                                    std::pair{bigrasp::testing::TestHand::kUnderactuated3, true}}) {
    const fs::path profile_path = bigrasp::testing::WriteTestRobot(scratch.string(), hand, rigid);
    const std::string name = profile_path.stem().string();
    const std::string urdf_name = Replace(name, "_rigid", "");
    const std::string p = Replace(ReadFile(profile_path), "\"" + urdf_name + ".urdf\"", "\"robot.urdf\"");
    WriteSeed(dir, "gen_" + name, ReadFile(scratch / (urdf_name + ".urdf")) + sep + p, kMaxLenRobot);
  }
  // Reproducers of fixed findings: one folder each with robot.urdf, robot.json [, robot.srdf].
  const fs::path regressions = source_dir / "tests/data/fuzz_regressions/robot";
  if (fs::is_directory(regressions)) {
    for (const auto& e : fs::directory_iterator(regressions)) {
      if (!e.is_directory()) continue;
      std::string input = ReadFile(e.path() / "robot.urdf") + sep + ReadFile(e.path() / "robot.json");
      if (fs::is_regular_file(e.path() / "robot.srdf")) input += sep + ReadFile(e.path() / "robot.srdf");
      WriteSeed(dir, "regression_" + e.path().filename().string(), input, kMaxLenRobot);
    }
  }
  // Third-party URDFs with the project's test profiles (tests/data/robots), read in place.
  for (const char* robot : {"pr2", "yumi"}) {
    const fs::path urdf_path = shared / "robots" / robot / (std::string(robot) + ".urdf");
    const fs::path profile_path = source_dir / "tests/data/robots" / (std::string(robot) + ".json");
    if (!fs::is_regular_file(urdf_path) || !fs::is_regular_file(profile_path)) continue;
    std::string prof = ReadFile(profile_path);
    const size_t key = prof.find("\"urdf\"");
    if (key == std::string::npos) continue;
    const size_t q1 = prof.find('"', prof.find(':', key) + 1), q2 = prof.find('"', q1 + 1);
    prof.replace(q1, q2 - q1 + 1, "\"robot.urdf\"");
    // Relative mesh names point into the shared folder (the loader checks that they exist).
    const std::string u = Replace(ReadFile(urdf_path), "filename=\"meshes/",
                                  "filename=\"" + fs::absolute(urdf_path.parent_path()).lexically_normal().string() + "/meshes/");
    WriteSeed(dir, std::string("shared_") + robot, u + sep + prof, kMaxLenRobot);
  }
}

std::string StripChecksum(const std::string& file) { return file.substr(0, file.size() - 64); }

void ReachSeeds(const fs::path& out, const fs::path& source_dir) {
  const fs::path dir = out / "reach_map";
  const fs::path scratch = out / "scratch";
  const fs::path regressions = source_dir / "tests/data/fuzz_regressions/reach_map";
  if (fs::is_directory(regressions)) {
    for (const auto& e : fs::directory_iterator(regressions)) {
      WriteSeed(dir, "regression_" + e.path().filename().string(), StripChecksum(ReadFile(e.path())), kMaxLenReach);
    }
  }
  struct Variant {
    const char* name;
    double cell;
    int divisions;
    uint64_t samples;
  };
  for (const Variant& v : {Variant{"empty", 0.5, 1, 0}, Variant{"coarse", 0.5, 1, 200}, Variant{"fine", 0.25, 2, 400},
                           Variant{"dense", 0.5, 2, 2000}}) {
    bigrasp::ReachGrid grid;
    grid.lower = bigrasp::Vec3(-1.0, -0.5, 0.0);
    grid.upper = bigrasp::Vec3(1.0, 0.5, 1.0);
    grid.cell_size = v.cell;
    grid.orientation_divisions = v.divisions;
    bigrasp::ReachMapInfo info;
    info.robot = "toy";
    info.profile_sha256 = std::string(64, 'a');
    info.chain = "arms";
    info.frame_a = "L";
    info.frame_b = "R";
    bigrasp::ReachBuildOptions opts;
    opts.samples = v.samples;
    opts.seed = 7;
    opts.threads = 1;
    // A toy sampler: positions in a ball that overhangs the box, random orientations, 10 % rejected.
    const bigrasp::PoseSamplerFactory factory = [] {
      return [](bigrasp::Rng& rng, bigrasp::Pose* X_AB) {
        if (rng.Uniform(0, 1) < 0.1) return false;
        const bigrasp::Quat q = bigrasp::Quat(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1),
                                              rng.Uniform(-1, 1)).normalized();
        X_AB->linear() = q.toRotationMatrix();
        X_AB->translation() = bigrasp::Vec3(rng.Uniform(-1.2, 1.2), rng.Uniform(-0.6, 0.6), rng.Uniform(0, 1.1));
        return true;
      };
    };
    const bigrasp::ReachMap map = bigrasp::ReachMap::Build(grid, info, factory, opts);
    const fs::path file = scratch / (std::string(v.name) + ".bgrmap");
    map.Save(file.string());
    WriteSeed(dir, std::string("gen_") + v.name, StripChecksum(ReadFile(file)), kMaxLenReach);
  }
}

void DbSeeds(const fs::path& out, const fs::path& source_dir) {
  namespace db = bigrasp::db;
  const fs::path dir = out / "grasp_db";
  const fs::path scratch = out / "scratch";
  const fs::path regressions = source_dir / "tests/data/fuzz_regressions/grasp_db";
  if (fs::is_directory(regressions)) {
    for (const auto& e : fs::directory_iterator(regressions)) {
      WriteSeed(dir, "regression_" + e.path().filename().string(), ReadFile(e.path()), kMaxLenDb);
    }
  }
  for (const int grasps : {0, 3}) {
    for (const bool wal : {true, false}) {
      const fs::path file = scratch / ("db_" + std::to_string(grasps) + (wal ? "_wal" : "_delete") + ".db");
      for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file.string() + suffix);
      {
        db::GraspDb g = db::GraspDb::Open(file.string(), db::OpenMode::kCreate);
        if (grasps > 0) {
          const db::testing::SeededDb s = db::testing::Seed(g);
          bigrasp::Rng rng(3);
          std::vector<db::GraspRecord> records;
          for (int a = 0; a < grasps; ++a) records.push_back(db::testing::RandomGrasp(rng, s.run_id, s.object_id, a, 4));
          g.InsertGrasps(records);
          db::RestPoseRecord rest;
          rest.probability = 0.75;
          rest.X_SO = db::testing::RandomPose(rng);
          g.SetRestPoses(s.object_id, {rest});
          db::RunObjectStats st;
          st.run_id = s.run_id;
          st.object_id = s.object_id;
          st.attempts = 10;
          st.valid_grasps = grasps;
          g.UpsertRunStats(st);
          g.SetObjectStatus(s.object_id, db::ObjectStatus::kExhausted, "100 attempts in a row without a grasp");
          g.FinishRun(s.run_id);
        }
      }
      if (!wal) {
        // The same content in rollback-journal mode (the file header's WAL flags cleared by SQLite).
        std::string bytes = ReadFile(file);
        if (bytes.size() > 19) bytes[18] = bytes[19] = 1;
        WriteSeed(dir, file.stem().string(), bytes, kMaxLenDb);
      } else {
        WriteSeed(dir, file.stem().string(), ReadFile(file), kMaxLenDb);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: fuzz_make_seeds OUT_DIR [SHARED_DATA_DIR]\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const fs::path shared = argc > 2 ? fs::path(argv[2]) : fs::path();
    for (const char* h : {"mesh", "robot", "reach_map", "grasp_db", "scratch"}) fs::create_directories(out / h);
    const fs::path source_dir = BIGRASP_SOURCE_DIR;
    MeshSeeds(out, source_dir, shared);
    RobotSeeds(out, source_dir, shared);
    ReachSeeds(out, source_dir);
    DbSeeds(out, source_dir);
    fs::remove_all(out / "scratch");
    std::cout << "fuzz_make_seeds: " << g_written << " seeds in " << out.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "fuzz_make_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
