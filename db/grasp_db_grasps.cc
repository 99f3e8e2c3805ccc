// GraspDb's grasp rows: validating and inserting grasps with their contacts (one transaction, a
// repeated (run, object, attempt) skipped; one prepared statement kept per connection, the joints,
// cluster_extents and contacts blobs encoded into reused buffers and bound without a copy), the
// robots' joint order and contact link names the blobs refer to (schema 4), the attempts already
// done (resume), counting and streaming grasps by GraspFilter with full decoding, reading one grasp,
// the Center of Arms box query through the R*Tree's groups (grasp_db_coa.cc), and the per-(run, object) grasp counts merging
// compares.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::BindPose;
using detail::Conn;
using detail::DumpJson;
using detail::FiniteColumn;
using detail::kFirstPoseColumn;
using detail::kPoseColumnNames;
using detail::Json;
using detail::kGraspColumns;
using detail::OpScope;
using detail::Stmt;
using detail::GetF64;
using detail::kContactBytes;
using detail::kContactsColumn;
using detail::kExtentsBytes;
using detail::kExtentsColumn;
using detail::kJointsColumn;
using detail::PutF64;
using detail::RobotNames;
using detail::UnitLength;

namespace {

void ValidateGrasp(const Conn& c, const GraspRecord& g) {
  auto bad = [&](const auto&... what) {
    c.Throw(StrCat("grasp (run ", g.run_id, ", object ", g.object_id, ", attempt ", g.attempt,
                           "): ", what...));
  };
  if (g.attempt < 0) bad("attempt ", g.attempt, " is negative");
  const std::pair<const char*, const PoseRecord*> poses[] = {
      {"left", &g.X_OL}, {"right", &g.X_OR}, {"coa", &g.X_OC}};
  for (const auto& [name, p] : poses) {
    for (double v : {p->x, p->y, p->z, p->qw, p->qx, p->qy, p->qz}) {
      if (!std::isfinite(v)) bad(name, " pose has a non-finite value ", v);
    }
    if (!UnitLength(p->qw, p->qx, p->qy, p->qz)) bad(name, " quaternion is not unit");
  }
  const std::pair<const char*, double> values[] = {
      {"epsilon", g.epsilon},        {"gws_volume", g.gws_volume},
      {"manip_left", g.manip_left},  {"manip_right", g.manip_right},
      {"cluster_volume", g.cluster_volume}};
  for (const auto& [name, v] : values) {
    if (!std::isfinite(v)) bad(name, " is not finite (", v, ")");
  }
  if (!(g.cluster_volume > 0)) bad("cluster_volume ", g.cluster_volume, " is not > 0");
  for (int k = 0; k < kClusterExtents; ++k) {
    if (!std::isfinite(g.cluster_extents[k])) bad("cluster_extents[", k, "] is not finite");
  }
  for (int k = 0; k < kClusterExtents; k += 2) {
    if (g.cluster_extents[k] > g.cluster_extents[k + 1])
      bad("cluster_extents[", k, "] > cluster_extents[", k + 1, "] (lo > hi)");
  }
  for (const auto& [name, v] : g.joints) {
    if (!std::isfinite(v)) bad("joint '", name, "' is not finite");
  }
  if (g.contacts.empty()) bad("no contacts");
  for (const auto& ct : g.contacts) {
    if (ct.hand != 'L' && ct.hand != 'R') bad("contact hand '", ct.hand, "' is not L or R");
    if (!ct.p_OQ_O.allFinite() || !ct.n_O.allFinite()) bad("contact has a non-finite value");
    // Stored as float32: a value beyond its range would become inf.
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(static_cast<float>(ct.p_OQ_O[k])) || !std::isfinite(static_cast<float>(ct.n_O[k])))
        bad("contact value ", std::abs(ct.p_OQ_O[k]) > std::abs(ct.n_O[k]) ? ct.p_OQ_O[k] : ct.n_O[k],
            " is beyond the float32 range of stored contacts");
    }
    const auto f = [](double v) { return static_cast<double>(static_cast<float>(v)); };
    if (!UnitLength(f(ct.n_O.x()), f(ct.n_O.y()), f(ct.n_O.z()))) bad("contact normal is not unit");
  }
  if (g.contacts.size() > static_cast<size_t>(std::numeric_limits<int>::max() / kContactBytes))
    bad(g.contacts.size(), " contacts");
}

const char* const kContactValueNames[] = {"contact px", "contact py", "contact pz",
                                          "contact nx", "contact ny", "contact nz"};

std::string FloatText(double v) { return StrCat(v); }

}  // namespace

namespace detail {

bool LoadRobotNames(const Conn& c, int64_t robot_id, RobotNames* out) {
  Stmt s(c, "SELECT joint_names, contact_links FROM robots WHERE id = ?");
  s.Bind(1, robot_id);
  if (!s.Step()) return false;
  auto strings = [&](int col, const char* column) {
    const Json j = Json::parse(s.Text(col), nullptr, false);
    bool ok = j.is_array();
    for (const auto& v : j) ok = ok && v.is_string();
    if (!ok) c.Throw(StrCat("robot ", robot_id, ": ", column, " is not a JSON array of names"));
    return j.get<std::vector<std::string>>();
  };
  RobotNames n;
  if (!s.IsNull(0)) n.joints = strings(0, "joint_names");
  n.links = strings(1, "contact_links");
  for (size_t i = 0; i < n.links.size(); ++i) n.link_index.emplace(n.links[i], static_cast<int>(i));
  *out = std::move(n);
  return true;
}

}  // namespace detail

int64_t GraspDb::Impl::RobotOfRun(int64_t run_id) const {
  const auto it = run_robot.find(run_id);
  if (it != run_robot.end()) return it->second;
  Stmt s(c, "SELECT robot_id FROM runs WHERE id = ?");
  s.Bind(1, run_id);
  if (!s.Step()) return 0;
  const int64_t robot = s.Int(0);
  run_robot.emplace(run_id, robot);
  return robot;
}

RobotNames& GraspDb::Impl::Names(int64_t robot_id, bool reload) const {
  auto it = robot_names.find(robot_id);
  if (it != robot_names.end() && !reload) return it->second;
  RobotNames n;
  if (!detail::LoadRobotNames(c, robot_id, &n)) c.Throw(StrCat("robot ", robot_id, " does not exist"));
  return robot_names[robot_id] = std::move(n);
}

namespace {

// The first difference between a grasp's joint names and its robot's joint order, in words.
std::string JointMismatch(const std::map<std::string, double>& joints, const std::vector<std::string>& order) {
  for (const std::string& name : order)
    if (!joints.count(name)) return StrCat("it has no joint '", name, "'");
  for (const auto& [name, v] : joints)
    if (std::find(order.begin(), order.end(), name) == order.end()) return StrCat("joint '", name, "' is not in it");
  return "the order differs";
}

}  // namespace

GraspRecord GraspDb::Impl::ReadGraspRow(const Stmt& s) const {
  GraspRecord g;
  g.id = s.Int(0);
  g.run_id = s.Int(1);
  g.object_id = s.Int(2);
  g.attempt = s.Int(3);
  // Every number finite (FiniteColumn): a damaged row fails the read with one line naming it.
  PoseRecord* const poses[] = {&g.X_OL, &g.X_OR, &g.X_OC};
  for (int p = 0; p < 3; ++p) {
    double v[7];
    for (int k = 0; k < 7; ++k) {
      v[k] = FiniteColumn(c, s, kFirstPoseColumn + 7 * p + k, g.id, kPoseColumnNames[7 * p + k]);
    }
    *poses[p] = PoseRecord{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  }
  auto damaged = [&](const auto&... what) {
    c.Throw(StrCat("grasp ", g.id, ": ", what..., " (run 'bigrasp db verify ", c.path, "')"));
  };
  const int64_t robot = RobotOfRun(g.run_id);
  if (robot == 0) damaged("run ", g.run_id, " does not exist");
  // joints: float64[n] in the robot's joint order.
  {
    if (!s.IsBlob(kJointsColumn)) damaged("joints is not a blob");
    const unsigned char* p = s.BlobData(kJointsColumn);
    const size_t bytes = s.BlobSize(kJointsColumn);
    const RobotNames* names = &Names(robot, false);
    if (!names->joints || names->joints->size() * 8 != bytes) names = &Names(robot, true);
    if (!names->joints) damaged("robot ", robot, " has no joint order (robots.joint_names is NULL)");
    if (bytes % 8 != 0 || bytes / 8 != names->joints->size())
      damaged("joints is ", bytes, " bytes; robot ", robot, "'s joint order has ", names->joints->size(),
              " joints (8 bytes each)");
    auto hint = g.joints.end();
    for (size_t k = 0; k < names->joints->size(); ++k) {
      const double v = GetF64(p + 8 * k);
      if (!std::isfinite(v)) damaged("joint '", (*names->joints)[k], "' is ", FloatText(v), ", not a finite number");
      hint = g.joints.emplace_hint(hint, (*names->joints)[k], v);
    }
  }
  g.epsilon = FiniteColumn(c, s, 26, g.id, "epsilon");
  g.gws_volume = FiniteColumn(c, s, 27, g.id, "gws_volume");
  g.manip_left = FiniteColumn(c, s, 28, g.id, "manip_left");
  g.manip_right = FiniteColumn(c, s, 29, g.id, "manip_right");
  g.cluster_volume = FiniteColumn(c, s, 30, g.id, "cluster_volume");
  {
    const unsigned char* p = s.BlobData(kExtentsColumn);
    if (!s.IsBlob(kExtentsColumn) || s.BlobSize(kExtentsColumn) != kExtentsBytes)
      damaged("cluster_extents is not a blob of 12 float64");
    for (int k = 0; k < kClusterExtents; ++k) {
      g.cluster_extents[k] = GetF64(p + 8 * k);
      if (!std::isfinite(g.cluster_extents[k])) damaged("cluster_extents[", k, "] is not a finite number");
    }
  }
  g.left_candidate = s.OptInt(32);
  g.right_candidate = s.OptInt(33);
  g.left_kind = CandidateKindFromName(s.Text(34));
  g.right_kind = CandidateKindFromName(s.Text(35));
  g.rest_pose = s.OptInt(36);
  {
    const unsigned char* p = s.BlobData(kContactsColumn);
    const size_t bytes = s.BlobSize(kContactsColumn);
    if (!s.IsBlob(kContactsColumn) || bytes % kContactBytes != 0)
      damaged("contacts is ", bytes, " bytes, not a blob of ", kContactBytes, "-byte contacts");
    const size_t n = bytes / kContactBytes;
    g.contacts.resize(n);
    const RobotNames* names = &Names(robot, false);
    for (size_t i = 0; i < n; ++i, p += kContactBytes) {
      ContactRecord& ct = g.contacts[i];
      ct.hand = static_cast<char>(p[0]);
      double v[6];
      const unsigned link = detail::DecodeContact(p, v);
      if (link >= names->links.size()) names = &Names(robot, true);
      if (link >= names->links.size())
        damaged("contact ", i, " has link index ", link, "; robot ", robot, " has ", names->links.size(),
                " contact_links");
      ct.link = names->links[link];
      for (int k = 0; k < 6; ++k) {
        if (!std::isfinite(v[k])) damaged(kContactValueNames[k], " is ", FloatText(v[k]), ", not a finite number");
      }
      ct.p_OQ_O = Vec3(v[0], v[1], v[2]);
      ct.n_O = Vec3(v[3], v[4], v[5]);
    }
  }
  return g;
}

// ---- grasps -------------------------------------------------------------------------------------

InsertResult GraspDb::InsertGrasps(const std::vector<GraspRecord>& grasps) {
  Conn& c = impl_->c;
  OpScope op(c, "insert grasps into");
  impl_->RequireWritable();
  for (const auto& g : grasps) ValidateGrasp(c, g);
  InsertResult result;
  Transaction([&] {
    if (!impl_->insert_grasp) {
      impl_->insert_grasp = std::make_unique<Stmt>(
          c,
          "INSERT INTO grasps (run_id, object_id, attempt, "
          "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
          "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
          "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, "
          "joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, "
          "cluster_extents, left_candidate, right_candidate, left_kind, right_kind, rest_pose, contacts) "
          "VALUES (?, ?, ?, "
          "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
          "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (run_id, object_id, attempt) DO NOTHING",
          Stmt::Persistent{});
    }
    if (!impl_->insert_rtree) {
      impl_->insert_rtree = std::make_unique<Stmt>(c, detail::CoaGroupInsertSql(), Stmt::Persistent{});
    }
    Stmt& ins = *impl_->insert_grasp;
    // The R*Tree gets one box per group of up to 32 stored grasps of one object near each other
    // (detail::InsertCoaGroups), written after all rows of the batch: the connection's triggers are
    // off (GraspDb::Open), and one R*Tree insert after another keeps the module's node blob handle
    // open. The rows keep the batch's order (the writer's attempt order: ids follow attempts).
    std::vector<detail::CoaEntry> stored;
    stored.reserve(grasps.size());
    std::vector<PhysicsRecord> verdicts;  // of the stored grasps that carry one (plan --validate)
    std::vector<unsigned char>& jb = impl_->joints_buf;
    std::vector<unsigned char>& cb = impl_->contacts_buf;
    std::vector<unsigned char>& eb = impl_->extents_buf;
    eb.resize(kExtentsBytes);
    for (const auto& g : grasps) {
      auto bad = [&](const auto&... what) {
        c.Throw(StrCat("grasp (run ", g.run_id, ", object ", g.object_id, ", attempt ", g.attempt, "): ", what...));
      };
      const int64_t robot = impl_->RobotOfRun(g.run_id);
      if (robot == 0) bad("run ", g.run_id, " does not exist (FOREIGN KEY constraint failed)");
      // Joints in the robot's order; the robot's first grasp sets it (under the write lock: the file's
      // value is re-read before that, another connection may have set it).
      RobotNames* names = &impl_->Names(robot, false);
      if (!names->joints) names = &impl_->Names(robot, true);
      if (!names->joints) {
        std::vector<std::string> order;
        order.reserve(g.joints.size());
        for (const auto& [name, v] : g.joints) order.push_back(name);
        Stmt up(c, "UPDATE robots SET joint_names = ? WHERE id = ?");
        up.Bind(1, DumpJson(Json(order))).Bind(2, robot);
        up.Run();
        names->joints = std::move(order);
      }
      const std::vector<std::string>& order = *names->joints;
      jb.resize(8 * order.size());
      bool same = g.joints.size() == order.size();
      size_t k = 0;
      for (auto it = g.joints.begin(); same && it != g.joints.end(); ++it, ++k) {
        same = it->first == order[k];
        PutF64(jb.data() + 8 * k, it->second);
      }
      if (!same)
        bad("its ", g.joints.size(), " joints do not match robot ", robot, "'s joint order (", order.size(),
            " joints, robots.joint_names, set by its first grasp): ", JointMismatch(g.joints, order));
      detail::EncodeExtents(g.cluster_extents, eb.data());
      // Contacts; a link not in the robot's contact_links is appended (re-read first, as above).
      cb.resize(kContactBytes * g.contacts.size());
      unsigned char* p = cb.data();
      for (const auto& ct : g.contacts) {
        auto li = names->link_index.find(ct.link);
        if (li == names->link_index.end()) {
          names = &impl_->Names(robot, true);
          li = names->link_index.find(ct.link);
          if (li == names->link_index.end()) {
            if (names->links.size() >= static_cast<size_t>(detail::kMaxContactLinks))
              bad("robot ", robot, " has ", names->links.size(), " contact links, the most a uint16 index holds");
            names->links.push_back(ct.link);
            li = names->link_index.emplace(ct.link, static_cast<int>(names->links.size() - 1)).first;
            Stmt up(c, "UPDATE robots SET contact_links = ? WHERE id = ?");
            up.Bind(1, DumpJson(Json(names->links))).Bind(2, robot);
            up.Run();
          }
        }
        const double v[6] = {ct.p_OQ_O.x(), ct.p_OQ_O.y(), ct.p_OQ_O.z(), ct.n_O.x(), ct.n_O.y(), ct.n_O.z()};
        detail::EncodeContact(static_cast<unsigned char>(ct.hand), static_cast<unsigned>(li->second), v, p);
        p += kContactBytes;
      }
      ins.Bind(1, g.run_id).Bind(2, g.object_id).Bind(3, g.attempt);
      int i = BindPose(ins, 4, g.X_OL);
      i = BindPose(ins, i, g.X_OR);
      i = BindPose(ins, i, g.X_OC);
      ins.BindBlobStatic(i++, jb.data(), jb.size());
      for (double v : {g.epsilon, g.gws_volume, g.manip_left, g.manip_right, g.cluster_volume}) {
        ins.Bind(i++, v);
      }
      ins.BindBlobStatic(i++, eb.data(), eb.size());
      ins.Bind(i++, g.left_candidate);
      ins.Bind(i++, g.right_candidate);
      ins.BindStaticText(i++, CandidateKindName(g.left_kind));
      ins.BindStaticText(i++, CandidateKindName(g.right_kind));
      ins.Bind(i++, g.rest_pose);
      ins.BindBlobStatic(i++, cb.data(), cb.size());
      try {
        while (ins.Step()) {
        }
      } catch (...) {
        ins.Reset();
        throw;
      }
      ins.Reset();
      if (sqlite3_changes(c.db) == 0) {
        ++result.skipped;
        continue;
      }
      ++result.inserted;
      stored.push_back({sqlite3_last_insert_rowid(c.db), g.object_id, g.X_OC.x, g.X_OC.y, g.X_OC.z});
      if (g.physics) {
        verdicts.push_back(*g.physics);
        verdicts.back().grasp_id = stored.back().id;
      }
    }
    detail::InsertCoaGroups(*impl_->insert_rtree, stored);
    if (!verdicts.empty()) UpsertPhysics(verdicts);  // the same transaction (a savepoint)
  });
  return result;
}

InsertResult GraspDb::InsertGrasps(std::vector<GraspRecord>* grasps) {
  const InsertResult r = InsertGrasps(static_cast<const std::vector<GraspRecord>&>(*grasps));
  OpScope op(impl_->c, "insert grasps into");
  Stmt s(impl_->c, "SELECT id FROM grasps WHERE run_id = ? AND object_id = ? AND attempt = ?");
  for (auto& g : *grasps) {
    s.Bind(1, g.run_id).Bind(2, g.object_id).Bind(3, g.attempt);
    g.id = s.Step() ? s.Int(0) : 0;
    s.Reset();
  }
  return r;
}

std::set<int64_t> GraspDb::AttemptsDone(int64_t run_id, int64_t object_id) const {
  OpScope op(impl_->c, "read attempts from");
  Stmt s(impl_->c, "SELECT attempt FROM grasps WHERE run_id = ? AND object_id = ?");
  s.Bind(1, run_id).Bind(2, object_id);
  std::set<int64_t> out;
  while (s.Step()) out.insert(s.Int(0));
  return out;
}

int64_t GraspDb::MaxAttempt(int64_t run_id, int64_t object_id) const {
  OpScope op(impl_->c, "read attempts from");
  Stmt s(impl_->c, "SELECT max(attempt) FROM grasps WHERE run_id = ? AND object_id = ?");
  s.Bind(1, run_id).Bind(2, object_id);
  if (!s.Step() || s.IsNull(0)) return -1;
  return s.Int(0);
}

namespace {
// WHERE clause for a filter; parameters bound in this order: object_id, run_id, min_epsilon,
// attempt_below, limit.
std::string FilterSql(const GraspFilter& f) {
  std::string sql = " WHERE 1";
  if (f.object_id) sql += " AND object_id = ?";
  if (f.run_id) sql += " AND run_id = ?";
  if (f.min_epsilon) sql += " AND epsilon >= ?";
  if (f.attempt_below) sql += " AND attempt < ?";
  return sql;
}
int BindFilter(Stmt& s, const GraspFilter& f) {
  int i = 1;
  if (f.object_id) s.Bind(i++, *f.object_id);
  if (f.run_id) s.Bind(i++, *f.run_id);
  if (f.min_epsilon) s.Bind(i++, *f.min_epsilon);
  if (f.attempt_below) s.Bind(i++, *f.attempt_below);
  return i;
}
}  // namespace

int64_t GraspDb::CountGrasps(const GraspFilter& filter) const {
  OpScope op(impl_->c, "count grasps in");
  Stmt s(impl_->c, ("SELECT count(*) FROM grasps" + FilterSql(filter)).c_str());
  BindFilter(s, filter);
  s.Step();
  const int64_t n = s.Int(0);
  return filter.limit ? std::min(n, *filter.limit) : n;
}

void GraspDb::ForEachGrasp(const GraspFilter& filter,
                           const std::function<void(const GraspRecord&)>& visit) const {
  OpScope op(impl_->c, "read grasps from");
  Stmt s(impl_->c, (std::string("SELECT ") + kGraspColumns + " FROM grasps" + FilterSql(filter) +
                    " ORDER BY run_id, object_id, attempt LIMIT ?")
                       .c_str());
  const int i = BindFilter(s, filter);
  s.Bind(i, filter.limit ? *filter.limit : int64_t{-1});
  while (s.Step()) visit(impl_->ReadGraspRow(s));
}

std::vector<GraspRecord> GraspDb::ReadGrasps(int64_t object_id, GraspFilter filter) const {
  filter.object_id = object_id;
  std::vector<GraspRecord> out;
  ForEachGrasp(filter, [&](const GraspRecord& g) { out.push_back(g); });
  return out;
}

std::optional<GraspRecord> GraspDb::ReadGrasp(int64_t grasp_id) const {
  OpScope op(impl_->c, "read grasp from");
  Stmt s(impl_->c, (std::string("SELECT ") + kGraspColumns + " FROM grasps WHERE id = ?").c_str());
  s.Bind(1, grasp_id);
  if (!s.Step()) return std::nullopt;
  return impl_->ReadGraspRow(s);
}

std::vector<int64_t> GraspDb::QueryCoaBox(int64_t object_id, const Box3& b) const {
  OpScope op(impl_->c, "query coa box in");
  // The R*Tree's groups prune (their float boxes contain the stored doubles); the exact test is on
  // the grasps they list.
  Stmt s(impl_->c,
         "SELECT id FROM grasps WHERE id BETWEEN ?8 AND ?9 AND +object_id = ?7 "
         "AND coa_x BETWEEN ?1 AND ?2 AND coa_y BETWEEN ?3 AND ?4 AND coa_z BETWEEN ?5 AND ?6 ORDER BY id");
  s.Bind(1, b.min.x()).Bind(2, b.max.x()).Bind(3, b.min.y()).Bind(4, b.max.y());
  s.Bind(5, b.min.z()).Bind(6, b.max.z()).Bind(7, object_id);
  std::vector<int64_t> out;
  for (const auto& [first, last] : detail::CoaRuns(impl_->c, object_id, b)) {
    s.Bind(8, first).Bind(9, last);
    while (s.Step()) out.push_back(s.Int(0));
    s.ResetKeepBindings();
  }
  return out;
}

std::map<std::pair<int64_t, int64_t>, int64_t> GraspDb::CountGraspsByRunObject() const {
  OpScope op(impl_->c, "count grasps in");
  Stmt s(impl_->c, "SELECT run_id, object_id, count(*) FROM grasps GROUP BY run_id, object_id");
  std::map<std::pair<int64_t, int64_t>, int64_t> out;
  while (s.Step()) out[{s.Int(0), s.Int(1)}] = s.Int(2);
  return out;
}

}  // namespace bigrasp::db
