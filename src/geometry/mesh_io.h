// Loading triangle meshes from files (assimp: OBJ, STL, PLY, OFF, COLLADA, glTF/GLB) and writing
// simple OBJ / binary STL. Loaded vertices are in metres in the file's root frame: every node of the
// scene is merged with its accumulated transform, COLLADA <unit> is honoured and COLLADA files are
// loaded Z-up (no Y-up rotation), as URDF meshes are. Vertices at identical positions are welded.
#pragma once

#include <cstdint>
#include <string>

#include "geometry/mesh.h"

namespace bigrasp {

struct MeshLoadOptions {
  /// Uniform scale applied after the file's own unit (e.g. 0.62 for the oversized bicycle). > 0.
  double scale = 1.0;
  /// Files larger than this (bytes) are refused before parsing (memory cap; assimp needs a few times
  /// the file size in memory).
  uint64_t max_bytes = 512ull << 20;
  /// Meshes with more triangles than this are refused (time and memory cap: loading costs about
  /// 0.3 KB and 1 us per triangle, the planner more). Counted before assimp parses the file where
  /// the format states it (binary STL header, PLY/OFF header, OBJ face lines, ASCII STL facets), else
  /// from the parsed scene. The CLI's --max-triangles.
  uint64_t max_triangles = 2'000'000;
  /// Every vertex coordinate (after scale) must lie within +-max_coordinate: bigrasp works in
  /// metres with the object near its origin (a mesh in other units, or a stray vertex at 1e30,
  /// breaks the float ray casts and the grids sized from the extent).
  double max_coordinate = 1e4;
};

/// What loading did besides producing the mesh.
struct MeshLoadStats {
  int scene_meshes = 0;          // assimp meshes referenced by nodes (instances counted once each)
  int dropped_degenerate = 0;    // zero-area triangles (after welding) that were dropped
  int dropped_non_triangles = 0; // points and lines in the file, ignored
  int welded_vertices = 0;       // vertices merged because they had the same position
};

/// Loads `path` as one triangle mesh (frame: the file's root frame, metres, times opts.scale).
/// Throws bigrasp::Error, one line each, for: a missing or unreadable file, an unsupported extension,
/// a file over opts.max_bytes, more than opts.max_triangles triangles, a binary STL whose size is not
/// the one its header's triangle count gives, a file assimp cannot parse (truncated, wrong content for
/// its extension), a file with 0 triangles, a vertex with a NaN/inf coordinate or one beyond
/// +-opts.max_coordinate. Degenerate (zero-area)
/// triangles are dropped and counted in stats; open edges, non-manifold edges and several parts are
/// kept (see AnalyzeMesh). stats may be null.
TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& opts = {}, MeshLoadStats* stats = nullptr);

/// Writes a Wavefront OBJ (vertices with 9 significant digits, 1-based faces). Throws on IO failure.
void WriteObj(const TriangleMesh& mesh, const std::string& path);
/// Writes a binary STL (float32). Throws on IO failure.
void WriteStl(const TriangleMesh& mesh, const std::string& path);

}  // namespace bigrasp
