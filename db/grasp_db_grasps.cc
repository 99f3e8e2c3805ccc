// GraspDb's grasp rows: validating and inserting grasps with their contacts (one transaction, a
// repeated (run, object, attempt) skipped), the attempts already done (resume), counting and
// streaming grasps by GraspFilter with full decoding (joints and cluster_extents JSON, contacts),
// reading one grasp, the Center of Arms box query through the R*Tree, and the per-(run, object)
// grasp counts merging compares.
#include <algorithm>
#include <cmath>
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
using detail::Cat;
using detail::Conn;
using detail::DumpJson;
using detail::FiniteColumn;
using detail::kFirstPoseColumn;
using detail::kPoseColumnNames;
using detail::Json;
using detail::kGraspColumns;
using detail::OpScope;
using detail::Stmt;
using detail::UnitLength;

namespace {

void ValidateGrasp(const Conn& c, const GraspRecord& g) {
  auto bad = [&](const auto&... what) {
    c.Throw(Cat("grasp (run ", g.run_id, ", object ", g.object_id, ", attempt ", g.attempt,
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
    if (!UnitLength(ct.n_O.x(), ct.n_O.y(), ct.n_O.z())) bad("contact normal is not unit");
  }
}

}  // namespace

GraspRecord GraspDb::Impl::ReadGraspRow(const Stmt& s, Stmt& contacts) const {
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
  const Json joints = Json::parse(s.Text(25), nullptr, false);
  if (!joints.is_object()) c.Throw(Cat("grasp ", g.id, ": joints is not a JSON object"));
  for (const auto& [name, v] : joints.items()) {
    if (!v.is_number()) c.Throw(Cat("grasp ", g.id, ": joint '", name, "' not a number"));
    if (!std::isfinite(v.get<double>())) c.Throw(Cat("grasp ", g.id, ": joint '", name, "' is not finite"));
    g.joints[name] = v.get<double>();
  }
  g.epsilon = FiniteColumn(c, s, 26, g.id, "epsilon");
  g.gws_volume = FiniteColumn(c, s, 27, g.id, "gws_volume");
  g.manip_left = FiniteColumn(c, s, 28, g.id, "manip_left");
  g.manip_right = FiniteColumn(c, s, 29, g.id, "manip_right");
  g.cluster_volume = FiniteColumn(c, s, 30, g.id, "cluster_volume");
  const Json ext = Json::parse(s.Text(31), nullptr, false);
  if (!ext.is_array() || ext.size() != kClusterExtents)
    c.Throw(Cat("grasp ", g.id, ": cluster_extents is not an array of 12 numbers"));
  for (int k = 0; k < kClusterExtents; ++k) {
    if (!ext[k].is_number() || !std::isfinite(ext[k].get<double>()))
      c.Throw(Cat("grasp ", g.id, ": cluster_extents[", k, "] is not a finite number"));
    g.cluster_extents[k] = ext[k].get<double>();
  }
  g.left_candidate = s.OptInt(32);
  g.right_candidate = s.OptInt(33);
  g.left_kind = CandidateKindFromName(s.Text(34));
  g.right_kind = CandidateKindFromName(s.Text(35));
  g.rest_pose = s.OptInt(36);
  contacts.Bind(1, g.id);
  while (contacts.Step()) {
    ContactRecord ct;
    const std::string hand = contacts.Text(0);
    ct.hand = hand.empty() ? '?' : hand[0];
    ct.link = contacts.Text(1);
    static const char* const kContactColumns[] = {"contact px", "contact py", "contact pz",
                                                  "contact nx", "contact ny", "contact nz"};
    double v[6];
    for (int k = 0; k < 6; ++k) v[k] = FiniteColumn(c, contacts, 2 + k, g.id, kContactColumns[k]);
    ct.p_OQ_O = Vec3(v[0], v[1], v[2]);
    ct.n_O = Vec3(v[3], v[4], v[5]);
    g.contacts.push_back(std::move(ct));
  }
  contacts.Reset();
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
    Stmt ins(c,
             "INSERT INTO grasps (run_id, object_id, attempt, "
             "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
             "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
             "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, "
             "joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, "
             "cluster_extents, left_candidate, right_candidate, left_kind, right_kind, rest_pose) "
             "VALUES (?, ?, ?, "
             "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
             "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (run_id, object_id, attempt) DO NOTHING");
    Stmt con(c,
             "INSERT INTO contacts (grasp_id, hand, link, px, py, pz, nx, ny, nz) "
             "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& g : grasps) {
      ins.Bind(1, g.run_id).Bind(2, g.object_id).Bind(3, g.attempt);
      int i = BindPose(ins, 4, g.X_OL);
      i = BindPose(ins, i, g.X_OR);
      i = BindPose(ins, i, g.X_OC);
      ins.Bind(i++, DumpJson(Json(g.joints)));
      for (double v : {g.epsilon, g.gws_volume, g.manip_left, g.manip_right, g.cluster_volume}) {
        ins.Bind(i++, v);
      }
      ins.Bind(i++, DumpJson(Json(g.cluster_extents)));
      ins.Bind(i++, g.left_candidate);
      ins.Bind(i++, g.right_candidate);
      ins.Bind(i++, std::string(CandidateKindName(g.left_kind)));
      ins.Bind(i++, std::string(CandidateKindName(g.right_kind)));
      ins.Bind(i++, g.rest_pose);
      ins.Run();
      if (sqlite3_changes(c.db) == 0) {
        ++result.skipped;
        continue;
      }
      ++result.inserted;
      const int64_t id = sqlite3_last_insert_rowid(c.db);
      for (const auto& ct : g.contacts) {
        con.Bind(1, id).Bind(2, std::string(1, ct.hand)).Bind(3, ct.link);
        con.Bind(4, ct.p_OQ_O.x()).Bind(5, ct.p_OQ_O.y()).Bind(6, ct.p_OQ_O.z());
        con.Bind(7, ct.n_O.x()).Bind(8, ct.n_O.y()).Bind(9, ct.n_O.z());
        con.Run();
      }
    }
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
  Stmt contacts(impl_->c,
                "SELECT hand, link, px, py, pz, nx, ny, nz FROM contacts WHERE grasp_id = ? "
                "ORDER BY rowid");
  while (s.Step()) visit(impl_->ReadGraspRow(s, contacts));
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
  Stmt contacts(impl_->c,
                "SELECT hand, link, px, py, pz, nx, ny, nz FROM contacts WHERE grasp_id = ? "
                "ORDER BY rowid");
  if (!s.Step()) return std::nullopt;
  return impl_->ReadGraspRow(s, contacts);
}

std::vector<int64_t> GraspDb::QueryCoaBox(int64_t object_id, const Box3& b) const {
  OpScope op(impl_->c, "query coa box in");
  // The R*Tree prunes (its float boxes contain the stored doubles); the exact test is on grasps.
  Stmt s(impl_->c,
         "SELECT g.id FROM grasps_coa_rtree AS r CROSS JOIN grasps AS g ON g.id = r.id "
         "WHERE r.max_x >= ?1 AND r.min_x <= ?2 AND r.max_y >= ?3 AND r.min_y <= ?4 "
         "AND r.max_z >= ?5 AND r.min_z <= ?6 AND g.object_id = ?7 "
         "AND g.coa_x BETWEEN ?1 AND ?2 AND g.coa_y BETWEEN ?3 AND ?4 AND g.coa_z BETWEEN ?5 AND ?6 "
         "ORDER BY g.id");
  s.Bind(1, b.min.x()).Bind(2, b.max.x()).Bind(3, b.min.y()).Bind(4, b.max.y());
  s.Bind(5, b.min.z()).Bind(6, b.max.z()).Bind(7, object_id);
  std::vector<int64_t> out;
  while (s.Step()) out.push_back(s.Int(0));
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
