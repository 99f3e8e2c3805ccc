// The MuJoCo check on real planner output (physics/grasp_physics.h): robots of the generated zoo
// (tests/data/robot_zoo.h) and the bundled ARMAR-III set up and planned on the bundled box through
// the CLI, then checked through the library: flat palms pressing the box hold, backed off or on
// one side they drop; each coupled hand type closes in MuJoCo to the joint values the planner
// stored. Object mass 0.1 kg (DexGraspBench's convention), the run's friction (mu 0.5).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "data/robot_zoo.h"
#include "shared_data.h"
#include "db/grasp_db.h"
#include "geometry/mesh_repair.h"
#include "kinematics/robot_profile.h"
#include "physics/convex_pieces.h"
#include "physics/grasp_physics.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;
using test::RunBigrasp;
using test::Slurp;

std::string Dir(const std::string& name) {
  const std::string d = std::string(BIGRASP_BINARY_DIR) + "/test_physics/" + name;
  fs::remove_all(d);
  fs::create_directories(d + "/lib");
  fs::copy_file(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj", d + "/lib/box.obj");
  return d;
}

struct Planned {
  std::string profile, db;
};

// robot init (zoo robots) and 8 grasps on the bundled box without a reachability map.
Planned Plan(const std::string& name, const std::string& urdf_or_profile, bool init) {
  const std::string d = Dir(name);
  Planned p{init ? d + "/robot.json" : urdf_or_profile, d + "/plan.db"};
  if (init) {
    const int st = RunBigrasp({"robot", "init", urdf_or_profile, "-o", p.profile}, d + "/init.out", d + "/init.err");
    EXPECT_EQ(st, 0) << Slurp(d + "/init.err");
  }
  const int st = RunBigrasp({"plan", "--robot", p.profile, "--objects", d + "/lib", "--grasps", "8", "--db", p.db,
                             "--seed", "4", "--threads", "2", "--no-reach", "--quiet"},
                            d + "/plan.out", d + "/plan.err");
  EXPECT_EQ(st, 0) << Slurp(d + "/plan.err");
  return p;
}

Planned PlanZoo(testing::ZooRobot r) {
  const std::string name = testing::ZooRobotName(r);
  const testing::ZooFiles f = testing::WriteZooRobot(std::string(BIGRASP_BINARY_DIR) + "/test_physics/zoo", r);
  return Plan(name, f.urdf, true);
}

struct Checked {
  std::vector<db::GraspRecord> grasps;
  std::vector<PhysicsVerdict> verdicts;
};

Checked Check(const Planned& p, const std::string& protocol,
              const std::function<void(db::GraspRecord*)>& edit = nullptr) {
  const RobotProfile profile = RobotProfile::Load(p.profile);
  const db::GraspDb gdb = db::GraspDb::Open(p.db, db::OpenMode::kReadOnly);
  const db::ObjectRecord obj = gdb.ListObjects().at(0);
  MeshLoadOptions lo;
  lo.scale = obj.scale;
  const TriangleMesh mesh = LoadRepairedMesh(obj.mesh_path, lo, MeshRepairOptions{});
  PhysicsModelOptions mo;
  mo.mass = 0.1;
  const GraspPhysics physics(profile, mesh, ComputeConvexPieces(mesh), obj, mo, PhysicsProtocol::Named(protocol));
  Checked c;
  c.grasps = gdb.ReadGrasps(obj.id);
  EXPECT_EQ(c.grasps.size(), 8u);
  for (db::GraspRecord& g : c.grasps) {
    if (edit) edit(&g);
    c.verdicts.push_back(physics.Check(g));
  }
  return c;
}

int Holding(const Checked& c) {
  return static_cast<int>(std::count_if(c.verdicts.begin(), c.verdicts.end(), [](const PhysicsVerdict& v) { return v.holds; }));
}

TEST(PhysicsHold, FlatPalmsPressingABoxHoldAndBackedOffOrOnOneSideDrop) {
  const Planned p = PlanZoo(testing::ZooRobot::kHumanoidRigid);  // rigid paddle hands: palm grasps only
  const Checked held = Check(p, "dexgraspbench");
  for (const db::GraspRecord& g : held.grasps) {
    EXPECT_EQ(g.left_kind, db::CandidateKind::kPalm);
    EXPECT_EQ(g.right_kind, db::CandidateKind::kPalm);
  }
  EXPECT_EQ(Holding(held), 8);  // measured 8 of 8
  for (const PhysicsVerdict& v : held.verdicts) EXPECT_GT(v.contacts_closed[0] * v.contacts_closed[1], 0);
  const Checked off = Check(p, "hands-off-5cm");
  EXPECT_EQ(Holding(off), 0);  // measured 0 of 8
  for (const PhysicsVerdict& v : off.verdicts) EXPECT_EQ(v.contacts_closed[0] + v.contacts_closed[1], 0);
  // One side only: the right palm backed off 5 cm along its approach axis, the left one pressing.
  const Checked one_sided = Check(p, "dexgraspbench", [](db::GraspRecord* g) {
    Pose X = g->X_OR.ToPose();
    X.translation() -= 0.05 * X.linear().col(2);
    g->X_OR = db::PoseRecord::FromPose(X);
  });
  EXPECT_EQ(Holding(one_sided), 0);  // measured 0 of 8
}

// Largest |simulated - stored| hand joint value after the closing over the medial (closing) hands.
double WorstClosing(const Checked& c, std::string* joint) {
  double worst = 0;
  for (size_t i = 0; i < c.grasps.size(); ++i) {
    const PhysicsVerdict& v = c.verdicts[i];
    for (int h = 0; h < 2; ++h) {
      const db::CandidateKind kind = h == 0 ? c.grasps[i].left_kind : c.grasps[i].right_kind;
      if (kind != db::CandidateKind::kMedial) continue;
      EXPECT_EQ(v.closed_q[h].size(), v.stored_q[h].size());
      for (size_t j = 0; j < v.closed_q[h].size(); ++j) {
        const double e = std::abs(v.closed_q[h][j] - v.stored_q[h][j]);
        if (e > worst) worst = e, *joint = v.hand_joint_names[h][j];
      }
    }
  }
  return worst;
}

TEST(PhysicsHold, CoupledHandsCloseToTheStoredJointValues) {
  struct Case {
    std::string name;
    Planned planned;
    // rad (revolute) or m (prismatic). The targets lie one gain span (0.05 rad, 5 mm) past the
    // stored values, so a finger the object does not stop ends up to that far past them; one that
    // stops short by more shows a contact the planner did not see (measured values in comments).
    double tolerance;
  };
  const std::vector<Case> cases = {
      // WSG-style parallel jaws: a prismatic jaw and its <mimic multiplier="-1"> twin (m).
      {"sliding jaw", PlanZoo(testing::ZooRobot::kSlidingJaw), 0.005},  // measured 0.0039 m
      // Barrett-style underactuated fingers: phalanges <mimic> of a geometry-less drive joint (rad).
      {"underactuated", PlanZoo(testing::ZooRobot::kUnderactuated), 0.06},  // measured 0.050 rad
      // ARMAR-III: two independent joints per finger (rad).
      {"armar3", Plan("armar3", std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json", false),
       0.06},  // measured 0.025 rad
  };
  for (const Case& c : cases) {
    const Checked checked = Check(c.planned, "dexgraspbench");
    std::string joint;
    const double worst = WorstClosing(checked, &joint);
    std::printf("%s: worst |simulated - stored| closed joint value %.4f (%s); %d of 8 hold\n", c.name.c_str(), worst,
                joint.c_str(), Holding(checked));
    EXPECT_LE(worst, c.tolerance) << c.name << ": " << joint;
  }
}

// PR2's own gripper (../shared/data, robot init with no flag): a revolute finger pair whose tips are
// <mimic> followers with a small reach. Its tips are the weakest joints (20 N at a 3 cm reach), so
// the contact pushes them back a little from the stored values: the tolerance states it.
TEST(PhysicsHold, Pr2GripperClosesToTheStoredJointValues) {
  BIGRASP_NEEDS_SHARED_DATA();
  const Planned p = Plan("pr2", testing::SharedDataDir() + "/robots/pr2/pr2.urdf", true);
  const Checked checked = Check(p, "dexgraspbench");
  std::string joint;
  const double worst = WorstClosing(checked, &joint);
  std::printf("pr2: worst |simulated - stored| closed joint value %.4f (%s); %d of 8 hold\n", worst, joint.c_str(),
              Holding(checked));
  EXPECT_LE(worst, 0.1) << joint;  // measured 0.080 rad (a tip joint)
}

}  // namespace
}  // namespace bigrasp
