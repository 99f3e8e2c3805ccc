// Object meshes as scan libraries ship them: faces wound inward (per part, or single faces), and
// holes. RepairObjectMesh turns every part outward and closes the small holes before anything that
// decides inside from outside sees the mesh (medial axis, palm candidates, centre of mass, resting
// poses, the re-check); docs/objects.md ("Scans: winding and holes") states the rules.
//
// Orientation, per patch (triangles joined through manifold edges, i.e. edges used by exactly two
// triangles): every triangle is first made to agree with its patch's lowest-index triangle (a
// breadth-first walk across manifold edges reverses a neighbour that traverses the shared edge the
// same way), then the patch is turned outward by the sign of its signed volume about its area
// centroid. For a closed patch that is its enclosed volume (the reference point does not matter);
// for an open patch (holes left, open rims) it is the volume of the patch capped by the cone from
// the centroid, which a hole does not turn negative unless the hole is most of the surface. A patch
// whose |volume| is below 1e-6 of (its area)^(3/2) (a flat sheet, a fin) has no outside ("flat"); it
// gets a canonical winding instead: its first triangle's normal has a positive first non-zero
// coordinate. Reversing a triangle swaps its second and third corners, so an inward-wound copy
// of a mesh (every triangle (a, b, c) written (a, c, b)) becomes the original mesh exactly, bit for bit.
//
// Vertex numbering: after the orientation, vertices are renumbered by their first use in
// triangle-corner order (unused vertices last, in their order): a file that lists the same
// vertices in another order (or whose loader numbers them by first use in the file's winding)
// gives the same mesh. Meshes loaded from OBJ and STL are numbered that way already (so the repair
// leaves an outward, closed one bit for bit as loaded), COLLADA ones usually (`vase_aws.dae` is not).
//
// Holes: every loop of open edges (edges used by one triangle) is a hole. A loop is filled by
// CGAL::Polygon_mesh_processing::triangulate_hole_polyline (no new vertices; the triangles beside the
// loop guide it) when the patch it gives has at most max_hole_area_fraction of the mesh's area and
// the loop has at most max_hole_edges edges; a larger hole stays open and the mesh is a thin shell
// there (the planner then treats it as described in docs/objects.md: inside tests by the generalized
// winding number >= 0.5, candidates on rims and outer walls).
#pragma once

#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/mesh_io.h"

namespace bigrasp {

struct MeshRepairOptions {
  bool orient = true;  ///< make windings consistent and every patch outward
  /// A hole is filled when the patch closing it has at most this fraction of the mesh's area
  /// (0 = never fill). 1 % closes the holes of scans (missing faces, small punctures) and keeps open
  /// rims open (a glass's mouth is ~10 % of its area, a bowl's ~30 %).
  double max_hole_area_fraction = 0.01;
  /// A hole with more boundary edges is left open (the hole filler is cubic in the worst case).
  int max_hole_edges = 300;
};

struct MeshRepairReport {
  int patches = 0;                 ///< orientation patches (triangles joined by manifold edges)
  int reversed_to_agree = 0;       ///< triangles reversed to agree with their patch's first triangle
  int patches_turned_outward = 0;  ///< patches whose winding was reversed as a whole (inward before)
  int triangles_reversed = 0;      ///< triangles whose final winding differs from the input's
  int undecided_patches = 0;       ///< flat patches: no inside, wound canonically
  int conflicting_edges = 0;       ///< manifold edges the walk could not make consistent (non-orientable)
  int holes = 0;                   ///< loops of open edges found
  int holes_filled = 0;
  int fill_triangles = 0;          ///< triangles added by hole filling
  double filled_area = 0.0;        ///< m^2, the added triangles' area
  double mesh_area = 0.0;          ///< m^2, before filling
  int holes_open = 0;              ///< holes left open (too large, too long, or the filler found no patch)
  double largest_open_hole_area = 0.0;  ///< m^2 (the filler's patch, else the loop's vector area)
  /// The simple holes left open, each as its loop of vertex indices into the repaired mesh: the
  /// rims of a thin shell (ComputeShellRimCandidates).
  std::vector<std::vector<int>> open_loops;
  int open_edges_after = 0;        ///< open edges left (holes left open and open edges on no loop)
  bool closed_after = false;       ///< no open, non-manifold or inconsistent edge after the repair

  /// What the repair did, one line per kind of change ("orientation: ...", "holes: ..."), for
  /// `object info` and the planner's log; "unchanged" cases say so.
  std::vector<std::string> Lines() const;
  /// Nonempty when the mesh is still open after the repair: the thin-shell line naming the holes
  /// left and why (area over the limit, too many edges, no patch found); "open, not repaired
  /// (--no-mesh-repair): ..." when no repair was asked for.
  std::string open_reason;
};

/// Repairs mesh in place as described above (vertices are renumbered, never moved or added;
/// triangles are reversed and appended). Deterministic. O(T log T) plus the hole filler's time per hole.
MeshRepairReport RepairObjectMesh(TriangleMesh* mesh, const MeshRepairOptions& options = {});

/// LoadMesh, then RepairObjectMesh: how every object mesh is read (plan, `object info | candidates |
/// poses`, `db recheck`, pictures, `query --solve`). report and stats may be null.
TriangleMesh LoadRepairedMesh(const std::string& path, const MeshLoadOptions& load, const MeshRepairOptions& repair,
                              MeshRepairReport* report = nullptr, MeshLoadStats* stats = nullptr);

/// The mesh with every triangle's winding reversed in the parts whose index (TrianglePartIds) is
/// listed, or in all parts when `parts` is empty: the inward-wound copies of tests and benchmarks.
TriangleMesh ReverseWinding(const TriangleMesh& mesh, const std::vector<int>& parts = {});

}  // namespace bigrasp
