// Medial axis of a triangle mesh as a set of inscribed spheres (paper III-A, "grid of medial spheres").
//
// Method: dense, seeded, area-uniform samples on the surface; their 3D Delaunay triangulation (CGAL);
// the Voronoi vertices (Delaunay circumcentres) that lie inside the object are the centres of the
// inscribed spheres, radius = distance to the cell's four sample points (the sphere is empty of
// samples), object angle = the largest angle between the vectors from the centre to those four points.
// Inside/outside: the generalized winding number w >= 0.5 (geometry/winding_number.h), which works for
// closed parts that touch and overlap (w = 2 in the overlap) and for open rims and sheets (w varies
// smoothly, ~0 beside a sheet). Shortcut (exact for closed parts, and most of the speed): a sphere
// touches the surface at its four samples; when all four triangle normals clearly say the centre is in
// front of the surface, it is outside; when all four say behind and the four samples lie on (nearly)
// closed parts, it is inside. Anything else asks the winding number. Spheres smaller than 3 sample
// spacings that are not clearly tangent at all four samples are dropped (flat Delaunay cells cutting
// the surface between samples: noise with random object angles).
// Samples that are buried inside another part of the same mesh (w >= 1 at a surface sample: 0.5 from
// their own surface plus 1 from the enclosing part) are dropped first, so overlapping parts (the
// bicycle's tubes) give the medial axis of their union, not spheres touching internal walls.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/mesh.h"
#include "medial/sphere_grid.h"

namespace bigrasp {

struct MedialOptions {
  /// Surface samples (before dropping buried ones). Sample spacing ~ sqrt(area / num_samples).
  int num_samples = 20000;
  /// Winding-number threshold for "inside" of a sphere centre.
  double inside_threshold = 0.5;
  /// Drop surface samples with winding number >= this (buried in another part); <= 0 disables.
  double buried_threshold = 1.0;
  /// Spheres with radius below min_radius_factor * sample spacing are dropped: flat Delaunay cells on
  /// the surface give such spheres, with random object angles (noise, not medial).
  double min_radius_factor = 1.0;
  /// Grid cell edge (metres); 0 = auto (4 x sample spacing).
  double grid_cell = 0.0;
};

struct MedialSphere {
  Vec3 p_OS;             // centre, object frame, metres
  double radius = 0;     // metres
  double object_angle = 0;  // radians, in [0, pi]
};

struct MedialAxis {
  std::vector<MedialSphere> spheres;  // deterministic order for a given (mesh, options, seed)
  SphereGrid grid;                    // over spheres[i].p_OS
  std::vector<Vec3> samples;          // surface samples used (after dropping buried ones)
  double sample_spacing = 0;          // sqrt(area / num_samples), metres
  int delaunay_cells = 0;             // finite Delaunay cells examined
  int buried_samples = 0;             // samples dropped as buried
  int winding_queries = 0;            // sphere centres whose normal vote was ambiguous (winding number used)
  Eigen::AlignedBox3d bounds;         // of the mesh
};

/// Computes the medial spheres of mesh (object frame O). Deterministic in (mesh, opts, seed), whatever
/// the thread count. Throws bigrasp::Error if the mesh has no area or too few samples survive (< 8).
/// Spheres whose centre is not inside (w < inside_threshold) are not returned.
MedialAxis ComputeMedialAxis(const TriangleMesh& mesh, const MedialOptions& opts, uint64_t seed);

/// num area-uniform random points on the surface; point i depends only on (seed, i).
std::vector<Vec3> SampleSurface(const TriangleMesh& mesh, int num, uint64_t seed);

}  // namespace bigrasp
