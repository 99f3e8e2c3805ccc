// Objects too big for one hand (issue 13): a generated 40 cm box and a 30 cm-diameter cylinder, the
// shared car wheel and the shared cardboard box at scale 2 each plan >= 20 grasps with the bundled
// robot (palm candidates join the medial ones), and every stored grasp passes the independent
// re-check (FK of the stored joints, contacts on the object and on their links, epsilon recomputed
// with qhull, collisions).
#include <gtest/gtest.h>

#include "shared_data.h"

#include <filesystem>
#include <string>

#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "pipeline/plan_object.h"
#include "query/recheck.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";

const pipeline::PlanSetup& Setup() {
  static const pipeline::PlanSetup s = [] {
    pipeline::RunSpec spec;
    spec.robot = kRobot;
    spec.seed = 3;
    spec.grasps = 20;
    spec.patience = 300;
    spec.use_reach_map = false;  // no map build in a test; the reach filter is not what is tested
    spec.object.medial.num_samples = 8000;
    return pipeline::MakePlanSetup(spec);
  }();
  return s;
}

void PlanAndRecheck(const std::string& mesh, double scale, const std::string& name, int min_palm_hands) {
  const std::string dir = ::testing::TempDir() + "/palm_grasps";
  fs::create_directories(dir);
  const std::string db_path = dir + "/" + name + ".db";
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db_path + ext);
  {
    pipeline::DbSink sink(db_path);
    const pipeline::ObjectResult r = pipeline::PlanObject(Setup(), {mesh, name, scale}, sink);
    ASSERT_EQ(r.outcome, pipeline::ObjectOutcome::kDone) << name << ": " << r.reason;
    EXPECT_EQ(r.grasps, 20);
  }
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  const db::ObjectRecord obj = *gdb.FindObject(name);
  MeshLoadOptions lo;
  lo.scale = obj.scale;
  const GraspRecheck recheck(*Setup().profile, LoadMesh(obj.mesh_path, lo), obj,
                             RecheckOptions::FromRunParams(gdb.ListRuns().at(0).params_json));
  int passed = 0, palm_hands = 0;
  const auto rows = gdb.ReadGrasps(obj.id);
  ASSERT_EQ(rows.size(), 20u);
  for (const db::GraspRecord& g : rows) {
    const auto problems = recheck.Check(g);
    std::string text;
    for (const auto& p : problems) text += "  " + p + "\n";
    EXPECT_TRUE(problems.empty()) << name << " grasp " << g.id << " (" << db::CandidateKindName(g.left_kind) << "/"
                                  << db::CandidateKindName(g.right_kind) << "):\n" << text;
    passed += problems.empty();
    palm_hands += (g.left_kind == db::CandidateKind::kPalm) + (g.right_kind == db::CandidateKind::kPalm);
  }
  EXPECT_GE(palm_hands, min_palm_hands) << name;
  std::printf("%s: %d of %zu grasps pass the re-check; %d of %zu hands press (palm candidates)\n", name.c_str(),
              passed, rows.size(), palm_hands, 2 * rows.size());
}

TEST(PalmGrasps, GeneratedBox40cm) {
  const std::string path = ::testing::TempDir() + "/palm_box40.obj";
  WriteObj(MakeBox(Vec3(0.4, 0.4, 0.4)), path);
  PlanAndRecheck(path, 1.0, "box40", 10);  // most hands press; medial spheres at the edges give the rest
}

TEST(PalmGrasps, GeneratedCylinder30cm) {
  const std::string path = ::testing::TempDir() + "/palm_cyl30.obj";
  WriteObj(MakeCylinder(0.15, 0.4, 64), path);
  PlanAndRecheck(path, 1.0, "cyl30", 1);
}

TEST(PalmGrasps, SharedCarWheel) {
  BIGRASP_NEEDS_SHARED_DATA();
  PlanAndRecheck(BIGRASP_SHARED_DATA "/objects/car_wheel.dae", 1.0, "car_wheel", 1);
}

TEST(PalmGrasps, SharedCardboardBoxAtScale2) {
  BIGRASP_NEEDS_SHARED_DATA();
  PlanAndRecheck(BIGRASP_SHARED_DATA "/objects/cardboard_box.dae", 2.0, "cardboard_box", 1);
}

}  // namespace
}  // namespace bigrasp
