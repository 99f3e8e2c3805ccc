#include "physics/validate.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/strings.h"

namespace bigrasp {

std::string MeshRepairKey(const MeshRepairOptions& r) {
  return StrPrintf("orient=%d max_hole_area_fraction=%.17g max_hole_edges=%d", r.orient ? 1 : 0,
                   r.max_hole_area_fraction, r.max_hole_edges);
}

ConvexPieces CachedConvexPieces(db::GraspDb* db, const db::ObjectRecord& object, const TriangleMesh& mesh_O,
                                const MeshRepairOptions& repair, const ConvexPieceOptions& options, bool* computed) {
  const std::string key = options.Key(), repair_key = MeshRepairKey(repair);
  if (db != nullptr) {
    if (auto blob = db->ReadConvexPieces(object.mesh_sha256, object.scale, repair_key, key)) {
      if (computed) *computed = false;
      return DecodeConvexPieces(*blob, key, "convex pieces of '" + object.name + "' in '" + db->path() + "'");
    }
  }
  ConvexPieces p = ComputeConvexPieces(mesh_O, options);
  if (computed) *computed = true;
  if (db != nullptr) db->StoreConvexPieces(object.mesh_sha256, object.scale, repair_key, key, EncodeConvexPieces(p), p.seconds);
  return p;
}

std::vector<PhysicsVerdict> CheckGrasps(const GraspPhysics& physics, const std::vector<db::GraspRecord>& grasps,
                                        int threads) {
  std::vector<PhysicsVerdict> out(grasps.size());
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, grasps.size(), [&](size_t i) { out[i] = physics.Check(grasps[i]); });
  });
  return out;
}

db::PhysicsRecord ToPhysicsRecord(const PhysicsVerdict& v, int64_t grasp_id, const std::string& protocol,
                                  const std::string& params_json) {
  db::PhysicsRecord r;
  r.grasp_id = grasp_id;
  r.protocol = protocol;
  r.holds = v.holds;
  r.holds_strict = v.holds_strict;
  r.slip_m = v.slip_m;
  r.slip_rad = v.slip_rad;
  r.worst_direction = v.worst_direction;
  r.sim_s = v.sim_s;
  r.reason = v.reason;
  r.params_json = params_json;
  return r;
}

}  // namespace bigrasp
