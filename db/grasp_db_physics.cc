// GraspDb's physics tables (schema 5): verdicts of `bigrasp validate` and the cached convex pieces
// of object meshes (docs/physics.md).
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::OpScope;
using detail::Stmt;

void GraspDb::UpsertPhysics(const std::vector<PhysicsRecord>& verdicts) {
  impl_->RequireWritable();
  Conn& c = impl_->c;
  OpScope op(c, "store physics verdicts in");
  static const std::set<std::string> kDirections = {"", "+x", "-x", "+y", "-y", "+z", "-z"};
  for (const PhysicsRecord& v : verdicts) {
    const std::string what = StrCat("physics verdict of grasp ", v.grasp_id, " (protocol '", v.protocol, "')");
    if (v.protocol.empty()) c.Throw(StrCat(what, ": empty protocol name"));
    if (!(std::isfinite(v.slip_m) && v.slip_m >= 0 && std::isfinite(v.slip_rad) && v.slip_rad >= 0))
      c.Throw(StrCat(what, ": slip must be finite and >= 0"));
    if (!(std::isfinite(v.sim_s) && v.sim_s >= 0)) c.Throw(StrCat(what, ": sim_s must be finite and >= 0"));
    if (!kDirections.count(v.worst_direction)) c.Throw(StrCat(what, ": bad direction '", v.worst_direction, "'"));
    if (!nlohmann::json::accept(v.params_json)) c.Throw(StrCat(what, ": params are not JSON"));
  }
  Transaction([&] {
    Stmt exists(c, "SELECT 1 FROM grasps WHERE id = ?");
    Stmt ins(c, "INSERT OR REPLACE INTO physics (grasp_id, protocol, holds, holds_strict, slip_m, slip_rad, "
                "worst_direction, sim_s, reason, params) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const PhysicsRecord& v : verdicts) {
      exists.Bind(1, v.grasp_id);
      const bool known = exists.Step();
      exists.Reset();
      if (!known) c.Throw(StrCat("physics verdict of grasp ", v.grasp_id, ": no such grasp"));
      ins.Bind(1, v.grasp_id).Bind(2, v.protocol).Bind(3, v.holds ? 1 : 0).Bind(4, v.holds_strict ? 1 : 0);
      ins.Bind(5, v.slip_m).Bind(6, v.slip_rad).Bind(7, v.worst_direction).Bind(8, v.sim_s).Bind(9, v.reason);
      ins.Bind(10, v.params_json);
      ins.Run();
    }
  });
}

std::vector<PhysicsRecord> GraspDb::ReadPhysics(std::optional<int64_t> object_id, const std::string& protocol) const {
  Stmt s(impl_->c,
         "SELECT p.grasp_id, p.protocol, p.holds, p.holds_strict, p.slip_m, p.slip_rad, p.worst_direction, p.sim_s, "
         "p.reason, p.params FROM physics AS p JOIN grasps AS g ON g.id = p.grasp_id "
         "WHERE (?1 IS NULL OR g.object_id = ?1) AND (?2 = '' OR p.protocol = ?2) ORDER BY p.grasp_id, p.protocol");
  s.Bind(1, object_id).Bind(2, protocol);
  std::vector<PhysicsRecord> out;
  while (s.Step()) {
    PhysicsRecord r;
    r.grasp_id = s.Int(0);
    r.protocol = s.Text(1);
    r.holds = s.Int(2) != 0;
    r.holds_strict = s.Int(3) != 0;
    r.slip_m = s.Double(4);
    r.slip_rad = s.Double(5);
    r.worst_direction = s.Text(6);
    r.sim_s = s.Double(7);
    r.reason = s.Text(8);
    r.params_json = s.Text(9);
    out.push_back(std::move(r));
  }
  return out;
}

std::map<int64_t, std::pair<int64_t, int64_t>> GraspDb::PhysicsShares(const std::string& protocol) const {
  Stmt s(impl_->c,
         "SELECT g.object_id, count(*), sum(p.holds) FROM physics AS p JOIN grasps AS g ON g.id = p.grasp_id "
         "WHERE p.protocol = ? GROUP BY g.object_id ORDER BY g.object_id");
  s.Bind(1, protocol);
  std::map<int64_t, std::pair<int64_t, int64_t>> out;
  while (s.Step()) out[s.Int(0)] = {s.Int(1), s.Int(2)};
  return out;
}

std::optional<std::string> GraspDb::ReadConvexPieces(const std::string& mesh_sha256, double scale,
                                                     const std::string& mesh_repair, const std::string& method) const {
  Stmt s(impl_->c, "SELECT pieces FROM convex_pieces WHERE mesh_sha256 = ? AND scale = ? AND mesh_repair = ? "
                   "AND method = ?");
  s.Bind(1, mesh_sha256).Bind(2, scale).Bind(3, mesh_repair).Bind(4, method);
  if (!s.Step()) return std::nullopt;
  const unsigned char* p = s.BlobData(0);
  return std::string(reinterpret_cast<const char*>(p), s.BlobSize(0));
}

void GraspDb::StoreConvexPieces(const std::string& mesh_sha256, double scale, const std::string& mesh_repair,
                                const std::string& method, const std::string& pieces, double seconds) {
  impl_->RequireWritable();
  Conn& c = impl_->c;
  OpScope op(c, "store convex pieces in");
  Stmt s(c, "INSERT OR REPLACE INTO convex_pieces (mesh_sha256, scale, mesh_repair, method, pieces, seconds) "
            "VALUES (?, ?, ?, ?, ?, ?)");
  s.Bind(1, mesh_sha256).Bind(2, scale).Bind(3, mesh_repair).Bind(4, method);
  s.BindBlob(5, pieces.data(), pieces.size()).Bind(6, seconds);
  s.Run();
}

}  // namespace bigrasp::db
