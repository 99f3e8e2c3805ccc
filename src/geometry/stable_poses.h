// Resting (quasi-static stable) poses of a rigid object on a horizontal plane, and their probabilities.
//
// Model (Goldberg et al. 1999, "Part pose statistics"; the stable pose analysis of Dex-Net, Mahler et
// al. 2017). Only the convex hull of the object touches a plane, so the candidate resting faces are
// the faces of the hull; coplanar hull facets are merged into one convex face polygon. A face is
// *stable* when the projection of the centre of mass M along the face normal falls strictly inside
// the face polygon: at least `edge_margin` inside every edge. The object is released with a random
// "down" direction g, uniform on the unit sphere as seen from M in the object frame O: it first
// lands on the hull face that the ray M + t g leaves the hull through (that face's "basin" is the
// set of such g, of solid angle = the face as seen from M). From an unstable face the object tips
// over the edge of the polygon nearest to M's projection (rolling about it lowers M) onto the face
// across that edge, and so on until a stable face is reached (quasi-static rolling, no bouncing).
// The probability of a stable pose is the solid angle of the union of the basins that end on it
// over 4 pi, estimated by counting `num_directions` directions of a Fibonacci sphere
// (deterministic, near-uniform), so the probabilities sum to 1. Unstable faces get no pose.
//
// Frames: O the object (the mesh's frame), S the support frame of one pose: z up, origin at M's
// projection onto the plane, the plane is z = 0 of S and the object rests on it (every hull vertex at
// z >= 0, M at (0, 0, h)). The rotation about z is free for a plane; fixed here: S's x axis is the
// object's x axis projected onto the plane (its y axis when x is (nearly, within 1e-6) normal to
// the face).
#pragma once

#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

struct StablePoseOptions {
  /// Directions of the Fibonacci sphere counted for the probabilities (>= 1). The error of a
  /// probability is of the order of 1 / num_directions per unit of basin perimeter; 20000 gives
  /// ~1e-3 on a cube.
  int num_directions = 20000;
  /// Metres M's projection must lie inside every edge of a face for the face to count as stable
  /// (>= 0). Faces closer than this to tipping are treated as unstable.
  double edge_margin = 1e-6;
  /// Metres: hull facets whose centrums are within this distance of a neighbour's plane are merged
  /// into one face (qhull's pre-merge option C-n). 0 = qhull's default (merge only facets coplanar
  /// within rounding, 'C-0'). Raise it for scanned meshes whose flat sides are slightly bumpy.
  double merge_distance = 0.0;
};

struct StablePose {
  /// Outward unit normal of the support face in O (points down, into the plane, when resting).
  Vec3 n_O = Vec3::Zero();
  /// M's projection onto the support plane (the origin of S), in O: a point on the plane.
  Vec3 p_OP_O = Vec3::Zero();
  /// Pose of the object in the support frame S (see the file comment).
  Pose X_SO = Pose::Identity();
  /// Fraction of the sphere of drop directions that ends on this face, in [0, 1].
  double probability = 0.0;
  /// Height of M above the plane (m): the distance from M to the face's plane.
  double com_height = 0.0;
  /// Area of the support polygon (m^2).
  double area = 0.0;
  /// The support polygon's corners in O, counter-clockwise seen from outside the hull (about n_O).
  std::vector<Vec3> polygon_O;
  /// Hull faces whose basins end here, this face included (>= 1).
  int basin_faces = 1;
  /// Distance (m) from M's projection to the nearest polygon edge: how far from tipping.
  double edge_clearance = 0.0;
};

/// The stable poses of mesh_O (vertices in O) with centre of mass p_OM_O, sorted by probability
/// (descending), then COM height (ascending), then the normal's x, y, z (ascending), so the order is
/// deterministic. The same input gives bit-identical output. Throws Error (naming mesh_O.source)
/// when the mesh has fewer than 4 vertices, is flat (no 3D hull), when p_OM_O is not strictly
/// inside the hull, or for bad options.
std::vector<StablePose> ComputeStablePoses(const TriangleMesh& mesh_O, const Vec3& p_OM_O,
                                           const StablePoseOptions& options = {});

/// Where resting poses are placed for planning: a horizontal table in the robot's base frame B.
struct RestingPlacement {
  /// The table frame T in B at table height 0: z up (opposite to gravity), its origin where the
  /// object's support frame S goes (the COM's projection). Height and yaw are applied in T.
  Pose X_BT = Pose::Identity();
  /// Table heights (m) along T's z: `height_steps` (>= 1) values evenly spaced from h_min to h_max
  /// inclusive (h_min <= h_max; one step gives the midpoint).
  double h_min = 0.0, h_max = 0.0;
  int height_steps = 1;
  /// Yaw angles about T's z: `yaw_steps` (>= 1) values 2 pi k / yaw_steps, k = 0.. (the yaw of a
  /// plane resting pose is free; see the file comment for yaw 0).
  int yaw_steps = 1;
};

/// The object poses X_BO to consider for resting pose `pose` on the table `placement`:
/// X_BO = X_BT * Translation(0, 0, h) * RotZ(yaw) * X_SO, heights outer (ascending), yaws inner
/// (ascending); height_steps * yaw_steps poses. In T every object vertex is at z >= h, the support
/// face at z = h, the COM at (0, 0, h + com_height). Throws Error for bad steps or h_min > h_max.
std::vector<Pose> RestingObjectPoses(const StablePose& pose, const RestingPlacement& placement);

/// The `n` (>= 1) directions of the Fibonacci sphere used above: unit vectors, z_i = 1 - (2 i + 1) / n,
/// longitude i * pi (3 - sqrt 5). Exposed for tests and other samplers.
std::vector<Vec3> FibonacciSphere(int n);

}  // namespace bigrasp
