// Convex pieces of an object mesh for the physics check (docs/physics.md, "Object pieces").
//
// MuJoCo 2.2 collides a mesh geom as the convex hull of its vertices, so a concave object (a
// vase's neck, a mug's handle) needs several convex pieces. Method "hacd-remap":
//  1. the mesh is decimated by vertex clustering on a grid of (bounding-box diagonal / cells)
//     (HACD's cost grows about quadratically with the triangle count: 56 s on the 7,808-triangle
//     bundled vase undecimated, ~1 s decimated to ~1,700 triangles);
//  2. HACD (Khamis Mamou's hierarchical approximate convex decomposition, Debian's
//     libbullet-extras-dev) partitions the decimated triangles into clusters of bounded concavity;
//  3. every ORIGINAL triangle joins the cluster of the decimated triangle nearest its centroid, and
//     each piece is the convex hull (qhull) of its original triangles' vertices, so the pieces lie
//     on the original surface wherever the surface is convex.
// The pieces are deterministic (no random numbers; HACD is deterministic for a given input).
// Frames: everything in the object frame O (m).
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

struct ConvexPieceOptions {
  /// Decimation grid: cell = bounding-box diagonal / decimate_cells.
  double decimate_cells = 30.0;
  /// HACD's maximum concavity, in HACD's normalised units (the mesh scaled so that its bounding box
  /// is 1000 units across).
  double concavity = 20.0;
  /// HACD's target vertex count per cluster hull (it only guides HACD's merging).
  int hacd_vertices_per_hull = 64;
  /// A piece keeps at most this many hull vertices (the farthest-point subset of its qhull hull):
  /// MuJoCo's convex collision cost grows with it.
  int max_vertices_per_piece = 128;
  /// Pieces thinner than this (m, smallest principal extent) are dropped (MuJoCo's qhull refuses
  /// near-flat hulls).
  double min_thickness = 0.001;
  /// The canonical description (method and every option) stored with cached pieces.
  std::string Key() const;
};

struct ConvexPieces {
  std::string key;                          ///< ConvexPieceOptions::Key() of the options used
  std::vector<std::vector<Vec3>> hulls_O;   ///< vertices of each convex piece (O frame, m)
  double seconds = 0.0;                     ///< computing time (not stored)
  int dropped_thin = 0;                     ///< pieces dropped as thinner than min_thickness (not stored)
};

/// Decomposes mesh_O (a repaired object mesh). Throws Error naming mesh_O.source if HACD fails or a
/// piece has no 3D hull and no piece is left.
ConvexPieces ComputeConvexPieces(const TriangleMesh& mesh_O, const ConvexPieceOptions& options = {});

/// Blob of the pieces (little-endian): uint32 piece count, per piece uint32 vertex count then
/// float64[3] per vertex. Decode throws Error (naming `what`) on a malformed blob.
std::string EncodeConvexPieces(const ConvexPieces& pieces);
ConvexPieces DecodeConvexPieces(const std::string& blob, const std::string& key, const std::string& what);

/// At most n of the points: the farthest-point subset starting from the lexicographically smallest
/// (deterministic).
std::vector<Vec3> FarthestPointSubset(const std::vector<Vec3>& points, int n);

/// How far the union of the pieces departs from the mesh surface (m), from area-weighted samples
/// (spacing `spacing`): `beyond`: points on the pieces' surfaces outside the object (inside =
/// generalized winding number >= 0.5), distance to the mesh (material the pieces add, e.g. a filled
/// concavity); `missing`: points on the mesh surface outside every piece, distance to the nearest
/// piece (material the pieces lose). Points inside contribute 0 to the means.
struct PieceSurfaceError {
  double beyond_mean = 0, beyond_p95 = 0, beyond_max = 0;
  double missing_mean = 0, missing_p95 = 0, missing_max = 0;
  int pieces = 0;
  int samples = 0;
};
PieceSurfaceError MeasurePieceSurfaceError(const TriangleMesh& mesh_O, const ConvexPieces& pieces, double spacing);

}  // namespace bigrasp
