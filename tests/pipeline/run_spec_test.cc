#include "pipeline/run_spec.h"

#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "core/version.h"
#include "db/digest.h"
#include "db/grasp_db.h"
#include "pipeline/grasp_sink.h"

#include <filesystem>

namespace bigrasp::pipeline {
namespace {

std::string ParamsOf(const RunSpec& spec) { return CanonicalParams(spec, ArmsMapIdentity(spec, "abc")).dump(); }

// Every result-shaping option is part of the run's identity: changing any one gives other params.
TEST(RunSpec, EveryOptionChangesTheParams) {
  const std::vector<std::pair<const char*, std::function<void(RunSpec&)>>> changes = {
      {"mu", [](RunSpec& s) { s.planner.wrench.mu = 0.4; }},
      {"cone_edges", [](RunSpec& s) { s.planner.wrench.cone_edges = 6; }},
      {"gws_volume", [](RunSpec& s) { s.planner.wrench.compute_volume = true; }},
      {"standoff", [](RunSpec& s) { s.planner.standoff = 0.01; }},
      {"clearance", [](RunSpec& s) { s.planner.open_hand_clearance = 0.002; }},
      {"closing_first", [](RunSpec& s) { s.planner.closing_first_max_candidates = 10; }},
      {"stored contact tolerance", [](RunSpec& s) { s.planner.stored_contact_tolerance = 2e-4; }},
      {"ik tol", [](RunSpec& s) { s.planner.ik.tol_position = 2e-4; }},
      {"ik max attempts", [](RunSpec& s) { s.planner.ik.max_attempts = 3; }},
      {"manip optimizer", [](RunSpec& s) { s.planner.manip.optimizer = ManipOptimizer::kPaper; }},
      {"cluster step", [](RunSpec& s) { s.planner.cluster.step_translation = 0.03; }},
      {"cluster resolve", [](RunSpec& s) { s.planner.cluster.resolve.ik.max_iterations = 41; }},
      {"hand sample spacing", [](RunSpec& s) { s.planner.hand_model.sample_spacing = 0.003; }},
      {"hand seed", [](RunSpec& s) { s.planner.hand_model.seed = 2; }},
      {"closing step", [](RunSpec& s) { s.planner.closing.fast_step_rad = 0.05; }},
      {"closing contact depth", [](RunSpec& s) { s.planner.closing.contact_depth = 0.0004; }},
      {"closing feature spacing", [](RunSpec& s) { s.planner.closing_object.feature_spacing = 0.003; }},
      {"distance bound", [](RunSpec& s) { s.planner.closing_object.distance_bound = false; }},
      {"distance fine cell", [](RunSpec& s) { s.planner.closing_object.distance.fine_cell = 0.003; }},
      {"medial samples", [](RunSpec& s) { s.object.medial.num_samples = 1000; }},
      {"medial seed", [](RunSpec& s) { s.object.seed = 7; }},
      {"object angle", [](RunSpec& s) { s.object.candidates.min_object_angle_deg = 110; }},
      {"rho_axis", [](RunSpec& s) { s.object.candidates.rho_axis = 0.02; }},
      {"rho_plane", [](RunSpec& s) { s.object.candidates.rho_plane = 0.3; }},
      {"reach query", [](RunSpec& s) { s.planner.reach_query.min_count = 2; }},
      {"no reach map", [](RunSpec& s) { s.use_reach_map = false; }},
      {"built map samples", [](RunSpec& s) { s.map_samples = 1000; }},
      {"map file", [](RunSpec& s) { s.arms_map = "x.reach"; }},
      {"palm candidates off", [](RunSpec& s) { s.object.palm.enabled = false; }},
      {"palm spacing", [](RunSpec& s) { s.object.palm.spacing = 0.04; }},
      {"palm flatness", [](RunSpec& s) { s.object.palm.flat_angle_deg = 20; }},
      {"palm gap", [](RunSpec& s) { s.planner.palm.gap = 3e-4; }},
      {"palm patch", [](RunSpec& s) { s.planner.palm.patch_depth = 5e-4; }},
      {"rest poses", [](RunSpec& s) { s.rest.poses = 2; }},
      {"rest pose", [](RunSpec& s) { s.rest.pose = 1; }},
      {"rest h_min", [](RunSpec& s) { s.rest.poses = 2; s.rest.h_min = 0.5; }},
      {"rest h_max", [](RunSpec& s) { s.rest.poses = 2; s.rest.h_max = 1.0; }},
      {"rest base map", [](RunSpec& s) { s.rest.poses = 2; s.rest.base_map_sha256 = "beef"; }},
      {"rest sphere", [](RunSpec& s) { s.rest.poses = 2; s.rest.projection.sphere_divisions = 16; }},
      {"rest yaws", [](RunSpec& s) { s.rest.poses = 2; s.rest.projection.yaw_steps = 180; }},
      {"rest merge", [](RunSpec& s) { s.rest.poses = 2; s.rest.stable.merge_distance = 0.003; }},
  };
  const RunSpec base;
  std::set<std::string> seen = {ParamsOf(base)};
  for (const auto& [what, change] : changes) {
    RunSpec s = base;
    change(s);
    EXPECT_TRUE(seen.insert(ParamsOf(s)).second) << what << " does not change the run's params";
  }
}

// Budgets and threads decide how many attempts run, not what an attempt gives.
TEST(RunSpec, BudgetsAndThreadsAreNotPartOfTheIdentity) {
  const RunSpec base;
  RunSpec s = base;
  s.grasps = 7;
  s.patience = 3;
  s.max_attempts = 99;
  s.threads = 5;
  s.checkpoint_interval_s = 0;
  s.save_arms_map = "/tmp/elsewhere.reach";
  EXPECT_EQ(ParamsOf(base), ParamsOf(s));
}

TEST(RunSpec, ParamsHoldVersionAndRevisionAndMapByContent) {
  RunSpec s;
  s.arms_map = "/some/path/arms.reach";
  const nlohmann::json p = CanonicalParams(s, ArmsMapIdentity(s, "deadbeef"));
  EXPECT_EQ(p["bigrasp_version"], Version());
  EXPECT_EQ(p["planner_revision"], kPlannerRevision);
  EXPECT_EQ(p["arms_map"]["file_sha256"], "deadbeef");
  EXPECT_EQ(p.dump().find("/some/path"), std::string::npos) << "the map's path is not its identity";
  RunSpec t = s;
  t.arms_map = "/other/place/arms.reach";
  EXPECT_EQ(p, CanonicalParams(t, ArmsMapIdentity(t, "deadbeef")));
  EXPECT_EQ(ParamsSha256(p).size(), 64u);
}

TEST(RunSpec, ObjectSeedsDependOnSeedAndName) {
  EXPECT_EQ(ObjectSeed(1, "vase"), ObjectSeed(1, "vase"));
  EXPECT_NE(ObjectSeed(1, "vase"), ObjectSeed(2, "vase"));
  EXPECT_NE(ObjectSeed(1, "vase"), ObjectSeed(1, "vase2"));
  EXPECT_NE(ObjectSeed(1, "ab"), ObjectSeed(1, "ba"));
  std::set<uint64_t> seeds;
  for (int i = 0; i < 1000; ++i) seeds.insert(ObjectSeed(1, "object_" + std::to_string(i)));
  EXPECT_EQ(seeds.size(), 1000u);
}

}  // namespace
}  // namespace bigrasp::pipeline

namespace bigrasp::pipeline {
namespace {

// One run-identity test for resume, merge and digest (issue 26): FindRun compared the stored
// params text byte for byte, merge and digest their canonical JSON, so a params text with other
// key order or spacing (written by another tool, or by a migration) was the same run for merge
// and a new run for resume.
TEST(RunIdentity, FindRunMatchesTheCanonicalParamsNotTheirText) {
  const std::string path = ::testing::TempDir() + "/run_identity.db";
  std::filesystem::remove(path);
  db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kCreate);
  db::RobotRecord robot;
  robot.name = "r";
  robot.profile_sha256 = "p";
  robot.urdf_sha256 = "u";
  const int64_t robot_id = gdb.UpsertRobot(robot);
  db::RunRecord run;
  run.robot_id = robot_id;
  run.seed = 5;
  run.params_json = "{\"b\": 2,   \"a\": [1, 2]}";
  const int64_t run_id = gdb.BeginRun(run);
  EXPECT_EQ(FindRun(gdb, robot_id, 5, "{\"a\":[1,2],\"b\":2}"), run_id);
  EXPECT_EQ(FindRun(gdb, robot_id, 5, "{\"a\":[1,2],\"b\":3}"), 0);
  EXPECT_EQ(FindRun(gdb, robot_id, 6, "{\"a\":[1,2],\"b\":2}"), 0);
  // The one hash: pipeline's of the params object and db's of the stored text agree.
  EXPECT_EQ(ParamsSha256(nlohmann::json::parse(run.params_json)), db::ParamsSha256(run.params_json));
  EXPECT_TRUE(db::SameParams(run.params_json, "{\"a\":[1,2],\"b\":2}"));
}

}  // namespace
}  // namespace bigrasp::pipeline

namespace bigrasp::pipeline {
namespace {

// The resume state is one typed record with one parser (issue 26): a damaged row is an error
// naming the field, not a silent restart from attempt 0 or from the last grasp.
TEST(ResumeState, DamagedResumeFieldsAreAnErrorNamingThem) {
  const std::string path = ::testing::TempDir() + "/resume_state.db";
  std::filesystem::remove(path);
  db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kCreate);
  db::RobotRecord robot;
  robot.name = "r";
  const int64_t robot_id = gdb.UpsertRobot(robot);
  db::RunRecord run;
  run.robot_id = robot_id;
  const int64_t run_id = gdb.BeginRun(run);
  db::ObjectRecord obj;
  obj.name = "o";
  obj.mesh_sha256 = "m";
  const int64_t object_id = gdb.UpsertObject(obj);
  auto state_with = [&](const std::string& extra) {
    db::RunObjectStats st;
    st.run_id = run_id;
    st.object_id = object_id;
    st.attempts = 7;
    st.extra_json = extra;
    gdb.UpsertRunStats(st);
    try {
      const ResumeState rs = ReadResumeState(gdb, run_id, object_id);
      return "first " + std::to_string(rs.first_attempt) + " streak " + std::to_string(rs.streak) + " before " +
             std::to_string(rs.rest_grasps_before);
    } catch (const Error& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(state_with("{\"next_attempt\": 7, \"streak\": 3, \"rest_grasps_before\": 2}"), "first 7 streak 3 before 2");
  EXPECT_NE(state_with("{\"next_attempt\": 7}").find("damaged resume state: 'next_attempt' without 'streak'"),
            std::string::npos);
  EXPECT_NE(state_with("{\"next_attempt\": -3, \"streak\": 0}").find("'next_attempt' is -3"), std::string::npos);
  EXPECT_NE(state_with("{\"next_attempt\": 7, \"streak\": \"x\"}").find("'streak' is \"x\""), std::string::npos);
  EXPECT_NE(state_with("{\"next_attempt\": 7, \"streak\": 1, \"rest_grasps_before\": 1.5}").find("rest_grasps_before"),
            std::string::npos);
}

}  // namespace
}  // namespace bigrasp::pipeline
