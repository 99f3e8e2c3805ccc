// The online query: R*Tree path == brute-force scan with the same predicate on a synthetic database,
// whole-body solve verified by FK on real planned grasps, hostile object names, broken files.
#include "query/query.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "collision/scene_collision.h"
#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "geometry/primitives.h"
#include "kinematics/ik.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"
#include "planner/planner.h"
#include "reach/robot_maps.h"

namespace bigrasp::query {
namespace {

namespace fs = std::filesystem;

std::string Armar3() { return std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json"; }

std::string Scratch(const std::string& name) {
  const fs::path dir = fs::path(BIGRASP_BINARY_DIR) / "test_scratch" / "query";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  fs::remove(p.string() + "-wal");
  fs::remove(p.string() + "-shm");
  return p.string();
}

const RobotProfile& Profile() {
  static const RobotProfile p = RobotProfile::Load(Armar3());
  return p;
}

// A small, coarse base map (fast to build, dense enough for the tests).
const ReachMap& BaseMap() {
  static const ReachMap map = [] {
    RobotReachOptions ro;
    ro.build.samples = 300000;
    ro.build.seed = 5;
    ro.build.threads = 2;
    ro.cell_size = 0.05;
    ro.orientation_divisions = 6;
    return BuildRobotReachMap(Profile(), ReachChainKind::kBase, ro);
  }();
  return map;
}

const Pose kX_BO = PoseFromXyzRpy(Vec3(0.55, 0.1, 1.0), Vec3(0.1, -0.05, 0.4));

// Random grasps: half with X_BC near a base-chain configuration's Center of Arms (likely reachable),
// half anywhere in a 4 m box (mostly outside the map, so the R*Tree has something to cut).
std::vector<db::GraspRecord> SyntheticGrasps(int64_t run_id, int64_t object_id, int n, uint64_t seed) {
  const Chain base = Profile().BaseChain();
  ChainWorkspace ws(base);
  const Pose X_OB = kX_BO.inverse();
  std::vector<db::GraspRecord> out;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, i);
    Pose X_BC;
    if (i % 2 == 0) {
      X_BC = ChainForward(base, RandomChainQ(base, rng), ws);
      const Vec6 noise = (Vec6() << 0.08 * rng.Normal(), 0.08 * rng.Normal(), 0.08 * rng.Normal(),
                          0.3 * rng.Normal(), 0.3 * rng.Normal(), 0.3 * rng.Normal()).finished();
      X_BC = MoveLocal(X_BC, noise);
    } else {
      X_BC = Pose::Identity();
      X_BC.linear() = rng.UniformRotation().toRotationMatrix();
      X_BC.translation() = Vec3(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-1, 3));
    }
    db::GraspRecord g;
    g.run_id = run_id;
    g.object_id = object_id;
    g.attempt = i;
    g.X_OC = db::PoseRecord::FromPose(X_OB * X_BC);
    g.X_OL = db::PoseRecord::FromPose(X_OB * X_BC * PoseFromXyzRpy(Vec3(0.3, 0.3, 0), Vec3::Zero()));
    g.X_OR = db::PoseRecord::FromPose(X_OB * X_BC * PoseFromXyzRpy(Vec3(0.3, -0.3, 0), Vec3::Zero()));
    g.joints["Elbow_L"] = rng.Uniform(0, 1);
    g.epsilon = rng.Uniform(0.01, 0.3);
    g.gws_volume = rng.Uniform(0.1, 1);
    g.manip_left = rng.Uniform(0.01, 0.2);
    g.manip_right = rng.Uniform(0.01, 0.2);
    for (int k = 0; k < 6; ++k) {
      const double m = k < 3 ? 0.15 : 0.5;  // within max_cluster_translation = 0.2 m
      g.cluster_extents[2 * k] = -rng.Uniform(0.0, m);
      g.cluster_extents[2 * k + 1] = rng.Uniform(0.0, m);
    }
    g.cluster_volume = rng.Uniform(1e-6, 1e-3);
    db::ContactRecord c;
    c.hand = 'L';
    c.link = "Index_L_J1";
    g.contacts.push_back(c);
    out.push_back(g);
  }
  return out;
}

struct SyntheticDb {
  std::string path;
  int64_t grasps = 0;
};

SyntheticDb MakeSyntheticDb(const std::string& name, const std::string& object_name, int n) {
  SyntheticDb s;
  s.path = Scratch(name);
  db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kCreate);
  db::RobotRecord rr;
  rr.name = "armar3";
  rr.profile_sha256 = Profile().profile_sha256();
  rr.urdf_sha256 = Profile().urdf_sha256();
  const int64_t robot_id = gdb.UpsertRobot(rr);
  db::ObjectRecord orec;
  orec.name = object_name;
  orec.mesh_path = "synthetic.obj";
  orec.mesh_sha256 = std::string(64, '0');
  const int64_t object_id = gdb.UpsertObject(orec);
  // A second object whose grasps must never show up.
  orec.name = "other";
  const int64_t other_id = gdb.UpsertObject(orec);
  db::RunRecord run;
  run.robot_id = robot_id;
  const int64_t run_id = gdb.BeginRun(run);
  gdb.InsertGrasps(SyntheticGrasps(run_id, object_id, n, 11));
  gdb.InsertGrasps(SyntheticGrasps(run_id, other_id, 50, 12));
  s.grasps = n;
  return s;
}

std::set<int64_t> Ids(const QueryResult& r) {
  std::set<int64_t> out;
  for (const QueryHit& h : r.hits) out.insert(h.grasp_id);
  return out;
}

// The reference: every grasp of the object, the same predicate, no R*Tree.
std::set<int64_t> BruteForce(const db::GraspDb& gdb, const QueryOptions& o) {
  const int64_t object_id = gdb.FindObject(o.object)->id;
  const std::vector<Vec6> probes = ProbeOffsets(o.probes, o.probe_seed);
  std::set<int64_t> out;
  for (const db::GraspRecord& g : gdb.ReadGrasps(object_id)) {
    if (o.min_epsilon && g.epsilon < *o.min_epsilon) continue;
    QueryHit hit;
    if (EvaluateGrasp(BaseMap(), kX_BO, g, probes, o, &hit)) out.insert(g.id);
  }
  return out;
}

TEST(Query, ProbesFillTheClusterAndHitItsAxisEnds) {
  const std::vector<Vec6> u = ProbeOffsets(45, 1);
  ASSERT_EQ(u.size(), 45u);
  EXPECT_EQ(u[0].norm(), 0.0);
  for (const Vec6& v : u) EXPECT_LE(v.norm(), 1.0 + 1e-12);
  std::array<double, 12> e{-0.1, 0.2, -0.05, 0.05, 0, 0.1, -0.3, 0.2, -0.1, 0.1, -0.2, 0.4};
  const Pose X = PoseFromXyzRpy(Vec3(1, 2, 3), Vec3(0.3, 0.2, 0.1));
  // +x axis end: translated by hi_x along C's x.
  EXPECT_LT((ProbePose(X, e, u[2]).translation() - (X * Vec3(0.2, 0, 0))).norm(), 1e-12);
  EXPECT_LT((ProbePose(X, e, u[1]).translation() - (X * Vec3(-0.1, 0, 0))).norm(), 1e-12);
  // -roll axis end: rotated by lo_roll about C's x.
  EXPECT_NEAR(RotationAngle(ProbePose(X, e, u[7]), X), 0.3, 1e-12);
  // Same seed, same probes.
  EXPECT_EQ(ProbeOffsets(45, 1)[30], u[30]);
}

TEST(Query, ReachedBoundsContainEveryReachedPose) {
  const ReachMap& map = BaseMap();
  const db::Box3 b = ReachedPositionBounds(map);
  const Chain base = Profile().BaseChain();
  ChainWorkspace ws(base);
  Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Pose X = ChainForward(base, RandomChainQ(base, rng), ws);
    if (map.Count(X) > 0) {
      EXPECT_TRUE(b.Contains(X.translation()));
    }
  }
  // Tighter than the grid box on some axis (the map is not full).
  EXPECT_LT((b.max - b.min).prod(), (map.grid().upper - map.grid().lower).prod());
}

TEST(Query, RtreeResultEqualsBruteForceScan) {
  const SyntheticDb s = MakeSyntheticDb("synthetic.db", "synth", 600);
  const db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kReadOnly);
  std::set<bool> paths;  // R*Tree join and box-filtered scan both exercised
  for (bool free_xy : {false, true}) {
    for (std::optional<double> eps : {std::optional<double>(), std::optional<double>(0.15)}) {
      SCOPED_TRACE(std::string("free_xy ") + (free_xy ? "1" : "0") + " eps " + (eps ? "0.15" : "none"));
      QueryOptions o;
      o.object = "synth";
      o.top = 0;
      o.free_xy = free_xy;
      o.min_epsilon = eps;
      const QueryResult fast = RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
      paths.insert(fast.stats.rtree_used);
      const std::set<int64_t> ref = BruteForce(gdb, o);
      EXPECT_EQ(Ids(fast), ref);
      o.use_rtree = false;
      const QueryResult scan = RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
      EXPECT_EQ(Ids(scan), ref);
      // Non-trivial: some grasps reachable, some not, and the R*Tree box cut candidates (fixed base).
      EXPECT_GT(ref.size(), 5u);
      EXPECT_LT(static_cast<int64_t>(ref.size()), fast.stats.object_grasps);
      if (!free_xy) {
        if (!eps) {
          EXPECT_TRUE(fast.stats.rtree_used);  // with the filter the scan is cheaper
        }
        EXPECT_LT(fast.stats.candidates, scan.stats.candidates);
      }
      // Ranking: descending score, scores in [0, 1], same order on both paths.
      for (size_t i = 1; i < fast.hits.size(); ++i) EXPECT_GE(fast.hits[i - 1].score, fast.hits[i].score);
      for (const QueryHit& h : fast.hits) {
        EXPECT_GE(h.score, 0.0);
        EXPECT_LE(h.score, 1.0);
      }
      ASSERT_EQ(fast.hits.size(), scan.hits.size());
      for (size_t i = 0; i < fast.hits.size(); ++i) EXPECT_EQ(fast.hits[i].grasp_id, scan.hits[i].grasp_id);
    }
  }
  EXPECT_EQ(paths.size(), 2u) << "only one of the two read paths was exercised";
  // top K is a prefix of the full ranking.
  QueryOptions o;
  o.object = "synth";
  o.top = 0;
  const QueryResult all = RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
  o.top = 3;
  const QueryResult top = RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
  ASSERT_EQ(top.hits.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(top.hits[i].grasp_id, all.hits[i].grasp_id);
}

TEST(Query, BasePlacementCountsAgreeWithFixedBaseQueries) {
  const SyntheticDb s = MakeSyntheticDb("placement.db", "synth", 300);
  const db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kReadOnly);
  PlacementOptions po;
  po.query.object = "synth";
  po.radius = 0.3;
  po.step = 0.15;
  po.yaws = 2;
  po.top = 0;
  po.verify_top = 0;  // the score ranking itself (synthetic grasps do not solve)
  const Pose X_WO = kX_BO;  // W = the frame of a platform at the origin
  const PlacementResult r = BasePlacement(gdb, Profile(), BaseMap(), X_WO, po);
  ASSERT_EQ(r.nx, 5);
  ASSERT_FALSE(r.ranked.empty());
  int checked = 0;
  for (const Placement& p : r.ranked) {
    const Pose X_WB = PoseFromXyzRpy(Vec3(p.x, p.y, 0), Vec3(0, 0, p.yaw));
    QueryOptions qo = po.query;
    qo.top = 0;
    const QueryResult q = RunQuery(gdb, Profile(), BaseMap(), X_WB.inverse() * X_WO, qo);
    EXPECT_EQ(q.stats.reachable, p.reachable_grasps) << "at " << p.x << " " << p.y << " " << p.yaw;
    ++checked;
  }
  // Ranked descending; the heat map holds the best count over yaws.
  for (size_t i = 1; i < r.ranked.size(); ++i)
    EXPECT_GE(r.ranked[i - 1].reachable_grasps, r.ranked[i].reachable_grasps);
  EXPECT_EQ(*std::max_element(r.best_count.begin(), r.best_count.end()), r.ranked.front().reachable_grasps);
  EXPECT_GT(checked, 3);
}

TEST(Query, HostileObjectNameChangesNothing) {
  const SyntheticDb s = MakeSyntheticDb("hostile.db", "it's a vase", 40);
  const std::string hostile = "x'); DROP TABLE grasps;--";
  {
    const db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kReadWrite);
    QueryOptions o;
    o.object = hostile;
    try {
      RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
      FAIL() << "expected an Error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no object named 'x'); DROP TABLE grasps;--'"), std::string::npos)
          << e.what();
    }
    PlacementOptions po;
    po.query.object = "\" OR 1=1 --";
    EXPECT_THROW(BasePlacement(gdb, Profile(), BaseMap(), kX_BO, po), Error);
    // A name with a quote is found as itself.
    o.object = "it's a vase";
    EXPECT_NO_THROW(RunQuery(gdb, Profile(), BaseMap(), kX_BO, o));
  }
  const db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kReadOnly);
  EXPECT_EQ(gdb.CountGrasps(), s.grasps + 50);
  EXPECT_EQ(gdb.ListObjects().size(), 2u);
  EXPECT_TRUE(gdb.Verify().empty());
}

TEST(Query, CorruptOrForeignDatabaseGivesAClearError) {
  const std::string garbage = Scratch("garbage.db");
  {
    std::ofstream f(garbage, std::ios::binary);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>((i * 37) & 0xff));
  }
  try {
    db::GraspDb::Open(garbage, db::OpenMode::kReadOnly);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("open grasp db '" + garbage + "'"), std::string::npos) << e.what();
  }
  const std::string foreign = Scratch("foreign.db");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(foreign.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "CREATE TABLE grasps (id INTEGER PRIMARY KEY, name TEXT);", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  try {
    db::GraspDb::Open(foreign, db::OpenMode::kReadOnly);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a bigrasp database"), std::string::npos) << e.what();
  }
}

TEST(Query, WrongMapKindIsRejected) {
  const SyntheticDb s = MakeSyntheticDb("wrongmap.db", "synth", 10);
  const db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kReadOnly);
  ReachGrid grid;
  ReachMapInfo info;
  info.chain = "arms";
  info.profile_sha256 = RobotReachHash(Profile());
  const ReachMap arms(grid, info);
  QueryOptions o;
  o.object = "synth";
  EXPECT_THROW(RunQuery(gdb, Profile(), arms, kX_BO, o), Error);
}

// ---- the predicate and the score from their definitions ------------------------------------------
// docs/query.md ("Reachability predicate", "Score") and the query.h file comment, written out here
// without EvaluateGrasp or ProbePose: probe poses composed by hand, counts looked up through
// ReachMap::Count / CountFreeXY, the score from the stored fields.

// The 13 probe offsets the definition fixes: u_0 = 0, then -e_i, +e_i for i = x, y, z, roll, pitch,
// yaw (the order of ProbesFillTheClusterAndHitItsAxisEnds: u_1 = -x, u_2 = +x, ..., u_7 = -roll).
std::vector<Vec6> DefinedProbes() {
  std::vector<Vec6> u(1, Vec6::Zero());
  for (int i = 0; i < 6; ++i)
    for (double sign : {-1.0, 1.0}) u.push_back(sign * Vec6::Unit(i));
  return u;
}

enum class ProbeOrder { kTranslateThenRotate, kRotateThenTranslate };

// X_BC_k = X_BC * Translation(d_xyz) * Rotation(exp(d_rpy)), d_i = u_i * (u_i >= 0 ? hi_i : -lo_i)
// with stored extents [lo_i, hi_i] = [e[2i], e[2i+1]] (lo_i <= 0). kRotateThenTranslate is the
// other order, a frame bug the comparison must be able to see.
Pose DefinedProbePose(const Pose& X_BC, const std::array<double, db::kClusterExtents>& e, const Vec6& u,
                      ProbeOrder order = ProbeOrder::kTranslateThenRotate) {
  Vec6 d;
  for (int i = 0; i < 6; ++i) d[i] = u[i] * (u[i] >= 0 ? e[2 * i + 1] : -e[2 * i]);
  Pose T = Pose::Identity();
  T.translation() = d.head<3>();
  Pose R = Pose::Identity();
  const Vec3 w = d.tail<3>();
  if (w.norm() > 0) R.linear() = Eigen::AngleAxisd(w.norm(), w / w.norm()).toRotationMatrix();
  return order == ProbeOrder::kTranslateThenRotate ? X_BC * T * R : X_BC * R * T;
}

struct DefinedHit {
  int reachable_probes = 0;
  uint32_t best_count = 0;
  double score = 0;
};

// Every grasp of the object through the definition; the score over the reachable ones.
std::map<int64_t, DefinedHit> DefinedQuery(const db::GraspDb& gdb, const QueryOptions& o,
                                           const std::vector<Vec6>& probes,
                                           ProbeOrder order = ProbeOrder::kTranslateThenRotate) {
  const ReachMap& map = BaseMap();
  std::map<int64_t, DefinedHit> hits;
  std::map<int64_t, db::GraspRecord> rows;
  for (const db::GraspRecord& g : gdb.ReadGrasps(gdb.FindObject(o.object)->id)) {
    if (o.min_epsilon && g.epsilon < *o.min_epsilon) continue;
    const Pose X_BC = kX_BO * g.X_OC.ToPose();
    DefinedHit h;
    for (const Vec6& u : probes) {
      const Pose X_BC_k = DefinedProbePose(X_BC, g.cluster_extents, u, order);
      const uint32_t c = o.free_xy ? map.CountFreeXY(X_BC_k) : map.Count(X_BC_k);
      h.best_count = std::max(h.best_count, c);
      if (c >= o.min_count) ++h.reachable_probes;
    }
    if (h.reachable_probes == 0) continue;
    hits[g.id] = h;
    rows[g.id] = g;
  }
  double max_eps = 0, max_manip = 0, max_volume = 0;
  for (const auto& [id, g] : rows) {
    max_eps = std::max(max_eps, g.epsilon);
    max_manip = std::max(max_manip, std::min(g.manip_left, g.manip_right));
    max_volume = std::max(max_volume, g.cluster_volume);
  }
  for (auto& [id, h] : hits) {
    const db::GraspRecord& g = rows.at(id);
    h.score = (g.epsilon / max_eps) * (std::min(g.manip_left, g.manip_right) / max_manip) *
              (g.cluster_volume / max_volume) * (static_cast<double>(h.reachable_probes) / probes.size());
  }
  return hits;
}

TEST(Query, PredicateAndScoreMatchTheirDefinition) {
  const SyntheticDb s = MakeSyntheticDb("definition_" + std::to_string(getpid()) + ".db", "synth", 400);
  const db::GraspDb gdb = db::GraspDb::Open(s.path, db::OpenMode::kReadOnly);
  // The seeded probes (k >= 13) can only come from ProbeOffsets; the first 13 are the defined ones.
  const std::vector<Vec6> seeded = ProbeOffsets(45, 1);
  const std::vector<Vec6> defined = DefinedProbes();
  for (size_t k = 0; k < defined.size(); ++k) EXPECT_EQ(seeded[k], defined[k]) << "probe " << k;
  for (const Vec6& u : seeded) EXPECT_LE(u.norm(), 1.0 + 1e-12);
  int partial = 0;  // hits with some probes unreachable: the last score factor is not 1
  for (const int n : {13, 45}) {
    const std::vector<Vec6> probes = n == 13 ? defined : seeded;
    for (const bool free_xy : {false, true}) {
      for (const uint32_t min_count : {1u, 4u}) {
        SCOPED_TRACE("probes " + std::to_string(n) + " free_xy " + std::to_string(free_xy) + " min_count " +
                     std::to_string(min_count));
        QueryOptions o;
        o.object = "synth";
        o.top = 0;
        o.probes = n;
        o.probe_seed = 1;
        o.free_xy = free_xy;
        o.min_count = min_count;
        const QueryResult r = RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
        const std::map<int64_t, DefinedHit> want = DefinedQuery(gdb, o, probes);
        // Non-trivial: some grasps reachable, not all.
        EXPECT_GT(want.size(), 5u);
        EXPECT_LT(static_cast<int64_t>(want.size()), s.grasps);
        ASSERT_EQ(r.hits.size(), want.size());
        for (const QueryHit& h : r.hits) {
          SCOPED_TRACE("grasp " + std::to_string(h.grasp_id));
          const auto it = want.find(h.grasp_id);
          ASSERT_NE(it, want.end()) << "RunQuery reached a grasp the definition does not";
          EXPECT_EQ(h.reachable_probes, it->second.reachable_probes);
          EXPECT_EQ(h.best_count, it->second.best_count);
          // The same products of the same stored doubles in another order: rounding only.
          EXPECT_NEAR(h.score, it->second.score, 1e-12);
          partial += h.reachable_probes < n;
        }
      }
    }
  }
  EXPECT_GT(partial, 0) << "every hit reached all its probes: the probe fraction of the score was not tested";
  // The comparison sees a frame-order bug: rotating before translating changes the reachable
  // probes of some grasp.
  QueryOptions o;
  o.object = "synth";
  o.top = 0;
  o.probes = 45;
  const QueryResult r = RunQuery(gdb, Profile(), BaseMap(), kX_BO, o);
  const std::map<int64_t, DefinedHit> swapped = DefinedQuery(gdb, o, seeded, ProbeOrder::kRotateThenTranslate);
  int differ = static_cast<int>(swapped.size() != r.hits.size());
  for (const QueryHit& h : r.hits) {
    const auto it = swapped.find(h.grasp_id);
    differ += it == swapped.end() || it->second.reachable_probes != h.reachable_probes;
  }
  EXPECT_GT(differ, 0) << "rotate-then-translate gives RunQuery's result: the check cannot tell the orders apart";
}

// ---- whole-body solve on real planned grasps ------------------------------------------------------

TriangleMesh Bar() {
  TriangleMesh m = MakeCylinder(0.03, 0.6, 32);
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  TriangleMesh out;
  out.Append(m, X);
  return out;
}

std::vector<db::GraspRecord> PlannedGrasps() {
  static const std::vector<db::GraspRecord> grasps = [] {
    auto profile = std::make_shared<const RobotProfile>(RobotProfile::Load(Armar3()));
    const TriangleMesh object = Bar();
    MedialOptions mo;
    mo.num_samples = 6000;
    CandidateOptions co;
    co.max_radius = profile->hand(Side::kLeft).max_grasp_radius;
    std::vector<GraspCandidate> cands = ComputeCandidates(ComputeMedialAxis(object, mo, 1), co);
    RobotReachOptions ro;
    ro.build.samples = 2000000;
    ro.build.seed = 3;
    auto map = std::make_shared<const ReachMap>(BuildRobotReachMap(*profile, ReachChainKind::kArms, ro));
    PlannerContext context(profile, object, std::move(cands), map, PlannerOptions{});
    std::vector<db::GraspRecord> out;
    RunOptions run;
    run.seed = 17;
    run.target_grasps = 2;
    run.threads = 2;
    run.max_attempts = 400;
    run.on_attempt = [&](const AttemptResult& r) {
      if (!r.grasp) return true;
      const BimanualGrasp& g = *r.grasp;
      db::GraspRecord rec;
      rec.id = static_cast<int64_t>(out.size()) + 1;
      rec.X_OL = db::PoseRecord::FromPose(g.X_OL);
      rec.X_OR = db::PoseRecord::FromPose(g.X_OR);
      rec.X_OC = db::PoseRecord::FromPose(g.X_OC);
      const Chain arms = profile->ArmsChain();
      for (int i = 0; i < arms.dof(); ++i) rec.joints[arms.joint_names()[i]] = g.q_robot[arms.q_indices()[i]];
      // Closed fingers as `bigrasp plan` stores them (tools/cmd_plan.cc ToRecord).
      for (Side side : {Side::kLeft, Side::kRight})
        for (const FingerSpec& f : profile->hand(side).fingers)
          for (size_t k = 0; k < f.joints.size(); ++k) rec.joints[f.joints[k]] = g.q_robot[f.q_indices[k]];
      for (int k = 0; k < 12; ++k)
        rec.cluster_extents[k] = (k % 2 == 0) ? -g.cluster.extents[k] : g.cluster.extents[k];
      rec.cluster_volume = g.cluster.volume;
      out.push_back(rec);
      return true;
    };
    RunPlanner(context, run);
    return out;
  }();
  return grasps;
}

constexpr double kHandTolPosition = 1e-3;  // m: the brief's FK check
constexpr double kHandTolRotation = 1e-2;  // rad

void ExpectVerified(const db::GraspRecord& g, const Pose& X_BO, const WholeBodySolution& s) {
  ASSERT_EQ(s.status, SolveStatus::kSolved);
  // Independent FK check from the joint map (not from the solver's q).
  const RobotModel& model = Profile().model();
  VecX q = model.ZeroQ();
  for (const auto& [name, v] : s.joints) q[model.QIndex(name)] = v;
  EXPECT_TRUE(model.WithinLimits(q, 1e-9));
  const Pose X_BL = Profile().X_BG(Side::kLeft, q), X_BR = Profile().X_BG(Side::kRight, q);
  EXPECT_LT(TranslationDistance(X_BL, X_BO * g.X_OL.ToPose()), kHandTolPosition);
  EXPECT_LT(RotationAngle(X_BL, X_BO * g.X_OL.ToPose()), kHandTolRotation);
  EXPECT_LT(TranslationDistance(X_BR, X_BO * g.X_OR.ToPose()), kHandTolPosition);
  EXPECT_LT(RotationAngle(X_BR, X_BO * g.X_OR.ToPose()), kHandTolRotation);
}

TEST(Query, SolveWholeBodyAtAnExactlyReachablePose) {
  const std::vector<db::GraspRecord> grasps = PlannedGrasps();
  ASSERT_FALSE(grasps.empty());
  const Chain base = Profile().BaseChain();
  ChainWorkspace ws(base);
  Rng rng(21);
  for (const db::GraspRecord& g : grasps) {
    // Object placed so that the stored X_OC is exactly where the body puts C at some q_base.
    const VecX q_base = 0.5 * RandomChainQ(base, rng);
    const Pose X_BO = ChainForward(base, q_base, ws) * g.X_OC.ToPose().inverse();
    const WholeBodySolution s = SolveWholeBody(Profile(), g, X_BO, SolveOptions{});
    ExpectVerified(g, X_BO, s);
  }
}

TEST(Query, SolveWholeBodyMovesTheCenterOfArmsInsideTheCluster) {
  const std::vector<db::GraspRecord> grasps = PlannedGrasps();
  ASSERT_FALSE(grasps.empty());
  const Chain base = Profile().BaseChain();
  ChainWorkspace ws(base);
  Rng rng(22);
  int must_move = 0;
  for (const db::GraspRecord& g : grasps) {
    // The body reaches C at the stored X_OC moved by 0.8 of the cluster's +x end (C's lateral axis):
    // the 4-DoF body cannot translate C sideways without tilting it, so the stored X_OC itself is
    // usually off the body's reach and the arms have to move their Center of Arms.
    const VecX q_base = 0.5 * RandomChainQ(base, rng);
    Vec6 u = Vec6::Zero();
    u[0] = 0.8;
    const Pose X_OC_shift = ProbePose(g.X_OC.ToPose(), g.cluster_extents, u);
    const Pose X_BO = ChainForward(base, q_base, ws) * X_OC_shift.inverse();
    // How far the body alone stays from the stored X_BC (best of a base IK with restarts).
    IkOptions ik;
    ik.max_iterations = 3000;
    VecX q = VecX::Zero(base.dof());
    Rng ik_rng(5);
    const IkResult direct = SolveIk(base, X_BO * g.X_OC.ToPose(), ik, ik_rng, ws, &q);
    const WholeBodySolution s = SolveWholeBody(Profile(), g, X_BO, SolveOptions{});
    ExpectVerified(g, X_BO, s);
    if (direct.position_error > 2e-3 || direct.rotation_error > 2e-2) {
      ++must_move;
      EXPECT_GT(s.coa_shift_position + s.coa_shift_rotation, 1e-3);
    }
  }
  EXPECT_GT(must_move, 0) << "every shifted pose was reachable by the body alone; the test shows nothing";
}

// ---- final collision check ----------------------------------------------------------------------

// An object pose at which grasp g is exactly reachable (as in SolveWholeBodyAtAnExactlyReachablePose).
Pose ReachablePose(const db::GraspRecord& g, Rng& rng) {
  const Chain base = Profile().BaseChain();
  ChainWorkspace ws(base);
  const VecX q_base = 0.5 * RandomChainQ(base, rng);
  return ChainForward(base, q_base, ws) * g.X_OC.ToPose().inverse();
}

// The reference: the planner's scene (same groups: hands left out vs the object, all links in
// self-collision) on the returned joint map, through SceneCollision's own code path (X_OB).
bool ReferenceCollides(const TriangleMesh& object_O, const WholeBodySolution& s, const Pose& X_BO) {
  const RobotModel& model = Profile().model();
  VecX q = model.ZeroQ();
  for (const auto& [name, v] : s.joints) q[model.QIndex(name)] = v;
  const SceneCollision scene(Profile(), object_O);
  SceneCollisionWorkspace ws(scene);
  return scene.InCollision(q, X_BO.inverse(), SceneCollision::kHeld, ws);
}

bool IsHandLink(const std::string& name) {
  const RobotModel& model = Profile().model();
  for (Side side : {Side::kLeft, Side::kRight})
    for (int k : Profile().hand(side).link_indices)
      if (model.link(k).name == name) return true;
  return false;
}

TEST(Query, SolvedGraspWithClosedFingersOnTheObjectIsCollisionFree) {
  const std::vector<db::GraspRecord> grasps = PlannedGrasps();
  ASSERT_FALSE(grasps.empty());
  const TriangleMesh object_O = Bar();
  const SceneCollision collision(Profile(), object_O);
  // The object where the planner checked the grasp: base chain at zero (the planner's q_robot is
  // OpenHandsQ with the arms solved), so the whole body was verified free there. (A random base
  // pose, as SolveWholeBodyAtAnExactlyReachablePose uses, can tilt the hips until the bar meets the
  // platform: a real collision, not what this test is about.)
  const Chain base = Profile().BaseChain();
  ChainWorkspace base_ws(base);
  const Pose X_BC0 = ChainForward(base, VecX::Zero(base.dof()), base_ws);
  for (const db::GraspRecord& g : grasps) {
    const Pose X_BO = X_BC0 * g.X_OC.ToPose().inverse();
    const WholeBodySolution s = SolveWholeBody(Profile(), g, X_BO, SolveOptions{}, &collision);
    ExpectVerified(g, X_BO, s);
    EXPECT_TRUE(s.collision_checked);
    EXPECT_TRUE(s.stored_fingers);
    EXPECT_TRUE(s.collisions.empty()) << s.collisions.front().a << " / " << s.collisions.front().b;
    EXPECT_FALSE(ReferenceCollides(object_O, s, X_BO));
    // The closed fingers are the stored ones (not the open hand).
    for (const FingerSpec& f : Profile().hand(Side::kLeft).fingers)
      for (const std::string& j : f.joints) EXPECT_EQ(s.joints.at(j), g.joints.at(j)) << j;
    // Without a collision scene the result is the unchecked one (same joints: the same first start).
    const WholeBodySolution unchecked = SolveWholeBody(Profile(), g, X_BO, SolveOptions{});
    EXPECT_FALSE(unchecked.collision_checked);
    EXPECT_EQ(unchecked.joints, s.joints);
  }
}

TEST(Query, ArmThroughAnObstaclePartOfTheObjectIsInCollision) {
  const std::vector<db::GraspRecord> grasps = PlannedGrasps();
  ASSERT_FALSE(grasps.empty());
  const RobotModel& model = Profile().model();
  const int elbow = model.LinkIndex("Elbow_L"), wrist = model.LinkIndex("Wrist_1_L");
  Rng rng(21);
  for (const db::GraspRecord& g : grasps) {
    const Pose X_BO = ReachablePose(g, rng);
    const WholeBodySolution free = SolveWholeBody(Profile(), g, X_BO, SolveOptions{});
    ASSERT_EQ(free.status, SolveStatus::kSolved);
    // The object gets a plate (0.5 x 0.5 x 0.01 m) through the left elbow, normal to the forearm:
    // the grasp stays reachable (the bar is unchanged) but the left arm passes through the plate at
    // every configuration near this one.
    const std::vector<Pose> X_BK = model.ForwardKinematics(free.q_robot);
    const Vec3 p_BE = X_BK[elbow].translation();
    const Vec3 n_B = (X_BK[wrist].translation() - p_BE).normalized();
    Pose X_BP = Pose::Identity();
    X_BP.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), n_B).toRotationMatrix();
    X_BP.translation() = p_BE;
    TriangleMesh object_O = Bar();
    object_O.Append(MakeBox(Vec3(0.5, 0.5, 0.01)), X_BO.inverse() * X_BP);
    const SceneCollision collision(Profile(), object_O);
    SolveOptions o;
    o.starts = 6;  // every start is tried (each collides): keep it short
    const WholeBodySolution s = SolveWholeBody(Profile(), g, X_BO, o, &collision);
    EXPECT_EQ(s.status, SolveStatus::kInCollision) << SolveStatusName(s.status);
    EXPECT_STREQ(SolveStatusName(s.status), "in_collision");
    EXPECT_TRUE(s.collision_checked);
    EXPECT_EQ(s.starts_tried, o.starts);
    EXPECT_GE(s.colliding_starts, 1);
    // Still verified by FK: in_collision is about the body, not the hands.
    EXPECT_LT(s.left_position_error, kHandTolPosition);
    EXPECT_LT(s.right_position_error, kHandTolPosition);
    EXPECT_TRUE(ReferenceCollides(object_O, s, X_BO));
    bool arm_vs_object = false;
    for (const SceneCollision::Pair& p : s.collisions) {
      EXPECT_GE(model.LinkIndex(p.a), 0);
      if (p.b == "object") {
        EXPECT_FALSE(IsHandLink(p.a)) << p.a << ": hand links vs the object must not count";
        arm_vs_object = arm_vs_object || p.a.find("_L") != std::string::npos;
      }
    }
    EXPECT_TRUE(arm_vs_object) << "no left-arm link vs the plate among " << s.collisions.size() << " pairs";
  }
}

TEST(Query, CollidingPairsAgreeWithInCollision) {
  // Random configurations near a solved one, object = bar moved onto the body: CollidingPairs' verdict
  // (empty or not) equals SceneCollision kHeld, and every reported pair is a real link.
  const std::vector<db::GraspRecord> grasps = PlannedGrasps();
  ASSERT_FALSE(grasps.empty());
  const RobotModel& model = Profile().model();
  const TriangleMesh object_O = Bar();
  const SceneCollision scene(Profile(), object_O);
  SceneCollisionWorkspace ws(scene);
  Rng rng(31);
  int colliding = 0, free_count = 0;
  for (int i = 0; i < 60; ++i) {
    VecX q = model.ZeroQ();
    for (int k = 0; k < model.num_q(); ++k) q[k] = 0.6 * rng.Normal();
    q = q.cwiseMax(model.q_lower()).cwiseMin(model.q_upper());
    const Pose X_BO = PoseFromXyzRpy(Vec3(rng.Uniform(0.0, 0.7), rng.Uniform(-0.4, 0.4), rng.Uniform(0.6, 1.4)),
                                     Vec3(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3)));
    const std::vector<SceneCollision::Pair> pairs =
        scene.CollidingPairs(q, {}, X_BO.inverse(), SceneCollision::kHeld, ws);
    EXPECT_EQ(!pairs.empty(), scene.InCollision(q, X_BO.inverse(), SceneCollision::kHeld, ws)) << i;
    for (const auto& p : pairs) {
      EXPECT_GE(model.LinkIndex(p.a), 0);
      if (p.b != "object") EXPECT_GE(model.LinkIndex(p.b), 0);
      else EXPECT_FALSE(IsHandLink(p.a));
    }
    (pairs.empty() ? free_count : colliding)++;
  }
  EXPECT_GT(colliding, 0) << "no colliding sample: the comparison shows nothing";
  EXPECT_GT(free_count, 0) << "no free sample: the comparison shows nothing";
}

TEST(Query, ObjectMeshLoadErrorsNameTheFile) {
  db::ObjectRecord obj;
  obj.name = "vase";
  obj.mesh_path = "/nonexistent/moved/vase.obj";
  try {
    LoadObjectMesh(obj);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'/nonexistent/moved/vase.obj'"), std::string::npos) << m;
    EXPECT_NE(m.find("object 'vase'"), std::string::npos) << m;
    EXPECT_NE(m.find("--object-mesh"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  try {
    LoadObjectMesh(obj, "/also/missing.stl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'/also/missing.stl'"), std::string::npos) << e.what();
  }
  obj.mesh_path.clear();
  EXPECT_THROW(LoadObjectMesh(obj), Error);
  // The override wins, and the record's scale applies (mesh units -> metres).
  const std::string box = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";
  obj.scale = 1.0;
  const TriangleMesh m1 = LoadObjectMesh(obj, box);
  obj.scale = 2.0;
  const TriangleMesh m2 = LoadObjectMesh(obj, box);
  ASSERT_EQ(m1.vertices.size(), m2.vertices.size());
  ASSERT_FALSE(m1.vertices.empty());
  for (size_t i = 0; i < m1.vertices.size(); ++i) EXPECT_LT((2.0 * m1.vertices[i] - m2.vertices[i]).norm(), 1e-9);
}

}  // namespace
}  // namespace bigrasp::query
