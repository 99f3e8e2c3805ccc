// Validation of stored grasps with the physics check (grasp_physics.h) over a grasp database: the
// object meshes as their runs loaded them, convex pieces cached in the database, verdicts stored
// in its physics table (docs/physics.md). Used by `bigrasp validate` and `plan --validate`.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "geometry/mesh.h"
#include "geometry/mesh_repair.h"
#include "physics/convex_pieces.h"
#include "physics/grasp_physics.h"

namespace bigrasp {

/// The cache key of a load-time repair (convex_pieces.mesh_repair).
std::string MeshRepairKey(const MeshRepairOptions& repair);

/// The object's convex pieces for `mesh_O` (loaded with `repair`): from the database's cache if
/// stored, else computed and (db writable) stored. *computed tells which.
ConvexPieces CachedConvexPieces(db::GraspDb* db, const db::ObjectRecord& object, const TriangleMesh& mesh_O,
                                const MeshRepairOptions& repair, const ConvexPieceOptions& options, bool* computed);

/// Checks `grasps` (of one object and run) on `threads` threads (0 = all cores); verdicts in the
/// input order. Deterministic: each verdict depends on its grasp alone.
std::vector<PhysicsVerdict> CheckGrasps(const GraspPhysics& physics, const std::vector<db::GraspRecord>& grasps,
                                        int threads);

/// The database row of a verdict.
db::PhysicsRecord ToPhysicsRecord(const PhysicsVerdict& v, int64_t grasp_id, const std::string& protocol,
                                  const std::string& params_json);

}  // namespace bigrasp
