// GraspDb::ReadColumns (db/grasp_db_columns.cc) against the record read path (ForEachGrasp), which
// is the reference: the same grasps in the same order, every value equal, contacts flattened in
// stored order, the physics verdict joined, the filters, and the errors (two robots with different
// joints, a holds filter without verdicts, a damaged row).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/rng.h"
#include "db/db_test_util.h"
#include "db/grasp_db.h"

namespace bigrasp::db {
namespace {

using testing::ErrorOf;
using testing::RandomGrasp;
using testing::Seed;

std::string Path(const std::string& name) { return testing::FreshPath("grasp_columns", name); }

// Every column of row i equals the record's fields (the record read is the reference).
void ExpectRowEquals(const GraspColumns& c, size_t i, const GraspRecord& g, size_t* contact) {
  SCOPED_TRACE("grasp " + std::to_string(g.id));
  EXPECT_EQ(c.id[i], g.id);
  EXPECT_EQ(c.run_id[i], g.run_id);
  EXPECT_EQ(c.object_id[i], g.object_id);
  EXPECT_EQ(c.attempt[i], g.attempt);
  const PoseRecord* poses[] = {&g.X_OL, &g.X_OR, &g.X_OC};
  const std::vector<double>* mats[] = {&c.X_OL, &c.X_OR, &c.X_OC};
  for (int p = 0; p < 3; ++p) {
    const Eigen::Matrix4d M = poses[p]->ToPose().matrix();
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) EXPECT_EQ((*mats[p])[16 * i + 4 * r + k], M(r, k)) << p << " " << r << k;
  }
  ASSERT_EQ(c.joint_names.size(), g.joints.size());
  for (size_t k = 0; k < c.joint_names.size(); ++k)
    EXPECT_EQ(c.joints[i * c.joint_names.size() + k], g.joints.at(c.joint_names[k])) << c.joint_names[k];
  EXPECT_EQ(c.epsilon[i], g.epsilon);
  EXPECT_EQ(c.gws_volume[i], g.gws_volume);
  EXPECT_EQ(c.manip_left[i], g.manip_left);
  EXPECT_EQ(c.manip_right[i], g.manip_right);
  EXPECT_EQ(c.cluster_volume[i], g.cluster_volume);
  for (int k = 0; k < kClusterExtents; ++k) EXPECT_EQ(c.cluster_extents[12 * i + k], g.cluster_extents[k]);
  EXPECT_EQ(c.left_kind[i], g.left_kind == CandidateKind::kPalm ? 1 : 0);
  EXPECT_EQ(c.right_kind[i], g.right_kind == CandidateKind::kPalm ? 1 : 0);
  EXPECT_EQ(c.left_candidate[i], g.left_candidate.value_or(-1));
  EXPECT_EQ(c.right_candidate[i], g.right_candidate.value_or(-1));
  EXPECT_EQ(c.rest_pose[i], g.rest_pose.value_or(-1));
  for (const ContactRecord& ct : g.contacts) {
    const size_t j = (*contact)++;
    ASSERT_LT(j, c.contact_grasp.size());
    EXPECT_EQ(c.contact_grasp[j], static_cast<int64_t>(i));
    EXPECT_EQ(c.contact_hand[j], static_cast<uint8_t>(ct.hand));
    EXPECT_EQ(c.contact_links.at(c.contact_link[j]), ct.link);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(static_cast<double>(c.contact_p_O[3 * j + k]), ct.p_OQ_O[k]);
      EXPECT_EQ(static_cast<double>(c.contact_n_O[3 * j + k]), ct.n_O[k]);
    }
  }
}

TEST(GraspColumns, EqualTheRecordReadForEveryFilter) {
  const std::string path = Path("equal.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  const auto s = Seed(db);
  ObjectRecord box;
  box.name = "box";
  box.mesh_sha256 = std::string(64, 'd');
  const int64_t box_id = db.UpsertObject(box);
  Rng rng(11);
  std::vector<GraspRecord> g;
  for (int a = 0; a < 30; ++a) {
    GraspRecord r = RandomGrasp(rng, s.run_id, a % 3 == 0 ? box_id : s.object_id, a, 2 + a % 5);
    if (a % 4 == 1) r.left_kind = CandidateKind::kPalm;
    if (a % 7 == 2) r.rest_pose = a % 3;
    g.push_back(r);
  }
  db.InsertGrasps(&g);
  PhysicsRecord v;
  v.protocol = "dexgraspbench";
  v.params_json = "{}";
  std::vector<PhysicsRecord> verdicts;
  for (int a = 0; a < 30; a += 2) {
    v.grasp_id = g[a].id;
    v.holds = a % 4 == 0;
    v.slip_m = 0.001 * a;
    v.slip_rad = 0.01 * a;
    v.worst_direction = "+x";
    verdicts.push_back(v);
  }
  db.UpsertPhysics(verdicts);

  const std::vector<ColumnFilter> filters = [&] {
    std::vector<ColumnFilter> f(6);
    f[1].object_id = s.object_id;
    f[2].min_epsilon = 0.25;
    f[3].run_id = s.run_id;
    f[3].object_id = box_id;
    f[4].holds = true;
    f[5].holds = false;
    f[5].object_id = s.object_id;
    return f;
  }();
  for (size_t fi = 0; fi < filters.size(); ++fi) {
    SCOPED_TRACE("filter " + std::to_string(fi));
    const ColumnFilter& f = filters[fi];
    const GraspColumns c = db.ReadColumns(f);
    GraspFilter rf;
    rf.object_id = f.object_id;
    rf.run_id = f.run_id;
    rf.min_epsilon = f.min_epsilon;
    std::vector<GraspRecord> expected;
    db.ForEachGrasp(rf, [&](const GraspRecord& r) {
      const auto it = std::find_if(verdicts.begin(), verdicts.end(), [&](const PhysicsRecord& p) { return p.grasp_id == r.id; });
      if (f.holds && (it == verdicts.end() || it->holds != *f.holds)) return;
      expected.push_back(r);
    });
    ASSERT_EQ(c.n, static_cast<int64_t>(expected.size()));
    EXPECT_GT(c.n, 0);
    size_t contact = 0;
    for (size_t i = 0; i < expected.size(); ++i) {
      ExpectRowEquals(c, i, expected[i], &contact);
      const auto it = std::find_if(verdicts.begin(), verdicts.end(),
                                   [&](const PhysicsRecord& p) { return p.grasp_id == expected[i].id; });
      if (it == verdicts.end()) {
        EXPECT_EQ(c.holds[i], -1);
        EXPECT_TRUE(std::isnan(c.slip_m[i]));
      } else {
        EXPECT_EQ(c.holds[i], it->holds ? 1 : 0);
        EXPECT_EQ(c.slip_m[i], it->slip_m);
        EXPECT_EQ(c.slip_rad[i], it->slip_rad);
      }
    }
    EXPECT_EQ(contact, c.contact_grasp.size());
  }
  ColumnFilter no_contacts;
  no_contacts.contacts = false;
  const GraspColumns c = db.ReadColumns(no_contacts);
  EXPECT_EQ(c.n, 30);
  EXPECT_TRUE(c.contact_grasp.empty() && c.contact_p_O.empty());
}

TEST(GraspColumns, RefusesMixedJointOrdersMissingVerdictsAndDamagedRows) {
  const std::string path = Path("errors.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  const auto s = Seed(db);
  RobotRecord other;
  other.name = "yumi";
  other.profile_sha256 = std::string(64, 'e');
  other.urdf_sha256 = std::string(64, 'f');
  RunRecord run;
  run.robot_id = db.UpsertRobot(other);
  const int64_t run2 = db.BeginRun(run);
  Rng rng(2);
  std::vector<GraspRecord> g = {RandomGrasp(rng, s.run_id, s.object_id, 0), RandomGrasp(rng, run2, s.object_id, 0)};
  g[1].joints.erase(g[1].joints.begin());  // yumi: one joint fewer
  db.InsertGrasps(&g);
  EXPECT_NE(ErrorOf([&] { db.ReadColumns({}); }).find("whose joints differ; select one run"), std::string::npos);
  ColumnFilter one_run;
  one_run.run_id = run2;
  EXPECT_EQ(db.ReadColumns(one_run).joint_names.size(), g[1].joints.size());
  ColumnFilter holds;
  holds.holds = true;
  holds.object_id = s.object_id;
  EXPECT_NE(ErrorOf([&] { db.ReadColumns(holds); }).find("has no physics verdict under protocol 'dexgraspbench'"),
            std::string::npos);
  // A damaged row: a joints blob of 1 byte written behind the library's back.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, ("PRAGMA ignore_check_constraints = ON; UPDATE grasps SET joints = x'00' WHERE id = " + std::to_string(g[0].id)).c_str(),
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  ColumnFilter first;
  first.run_id = s.run_id;
  const std::string e = ErrorOf([&] { db.ReadColumns(first); });
  EXPECT_NE(e.find("read grasps from '" + path + "': grasp " + std::to_string(g[0].id) + ": joints is 1 bytes"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace bigrasp::db
