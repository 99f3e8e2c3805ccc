// Collision and distance queries between rigid shapes (FCL inside; no FCL types here).
//
// Frames: a CollisionGeometry is described in its own geometry frame G (mesh vertices as given;
// primitives centred at G's origin: Box with edge lengths `size` along x, y, z; Cylinder and Capsule
// with their axis along z, `len` the length of the cylindrical part, the capsule's hemispherical caps
// extending r beyond +-len/2). Poses X_WA are of the geometry frame in the world. Metres.
//
// Touching: FCL reports contact for shapes that overlap or touch within its numerical tolerance.
// Measured (tests/collision/collision_test.cc, TouchingBoxes): two boxes sharing a face exactly
// (gap 0) collide; a gap of 1e-9 m does not, nor does any positive gap >= 1e-9 m tested. Treat
// |gap| below ~1e-9 m as undefined.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

/// Immutable collision shape (a mesh BVH of OBBRSS nodes, or an FCL primitive), built once.
/// Cheap to copy (shared ownership); safe to use from many threads at once (FCL's OBBRSS traversal
/// reads the BVH through const references and relative transforms; FCL's AABB/k-DOP mesh paths,
/// which transform the model in place, are never used).
class CollisionGeometry {
 public:
  enum class Kind { kMesh, kBox, kCylinder, kSphere, kCapsule };

  /// Mesh BVH (OBBRSS). Throws bigrasp::Error for a mesh without triangles or with an
  /// out-of-range vertex index. Open meshes are fine (they are surfaces: a shape fully inside a
  /// closed mesh does NOT collide with it).
  static CollisionGeometry FromMesh(const TriangleMesh& mesh);
  /// Box with edge lengths size (all > 0), centred at G.
  static CollisionGeometry Box(const Vec3& size);
  /// Cylinder of radius r and length len along z, centred at G.
  static CollisionGeometry Cylinder(double r, double len);
  static CollisionGeometry Sphere(double r);
  /// Capsule: segment of length len along z, centred at G, swept by a sphere of radius r.
  static CollisionGeometry Capsule(double r, double len);

  Kind kind() const;
  /// Axis-aligned bounds in G.
  Eigen::AlignedBox3d local_bounds() const;
  /// Triangles for a mesh, 0 for primitives.
  int num_triangles() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  explicit CollisionGeometry(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

/// True iff a (at X_WA) and b (at X_WB) overlap or touch (see "Touching" above). Thread-safe.
bool Collide(const CollisionGeometry& a, const Pose& X_WA, const CollisionGeometry& b, const Pose& X_WB);

/// UNSIGNED distance [m] between a and b: > 0 when separated, 0 when they collide (penetration depth
/// is not computed). Accuracy: mesh pairs and mesh/primitive pairs use exact triangle distances
/// (rounding level); primitive/primitive pairs without a closed form use libccd's GJK with tolerance
/// 1e-9, measured within 2e-6 m of the exact mesh answer (tests). (FCL's own "indep" GJK was off by up to
/// 8 mm for box/box in the same test, so it is not used.) Thread-safe.
double Distance(const CollisionGeometry& a, const Pose& X_WA, const CollisionGeometry& b, const Pose& X_WB);

/// Which shapes AnyCollision tests: every shape of group_a against every shape of group_b
/// (group_a == group_b: pairs within the group). Shapes of the same body never collide with each
/// other; pairs of bodies registered with CollisionWorld::IgnorePair are skipped.
struct CollisionFilter {
  int group_a = 0;
  int group_b = 0;
  static CollisionFilter SelfCollision(int group) { return {group, group}; }
  static CollisionFilter Between(int group_a, int group_b) { return {group_a, group_b}; }
};

/// Immutable-after-setup description of a scene: shapes attached to bodies, bodies in groups
/// (e.g. 0 = robot, 1 = object), ignored body pairs. Query it through a CollisionWorldState per
/// thread.
class CollisionWorld {
 public:
  /// Attaches geometry to body `body` (>= 0) at X_BG (geometry frame in the body frame); returns the
  /// shape index. A body may have several shapes; all of a body's shapes must use the same group.
  int AddShape(const CollisionGeometry& geometry, int body, int group, const Pose& X_BG = Pose::Identity());
  /// Never report collisions between bodies a and b (order irrelevant), e.g. adjacent links.
  void IgnorePair(int body_a, int body_b);
  bool IsIgnored(int body_a, int body_b) const;

  int num_shapes() const { return static_cast<int>(shapes_.size()); }
  /// 1 + the largest body index used (SetPoses needs this many poses).
  int num_bodies() const { return num_bodies_; }

  struct Shape {
    CollisionGeometry geometry;
    int body;
    int group;
    Pose X_BG;
  };
  const std::vector<Shape>& shapes() const { return shapes_; }

 private:
  std::vector<Shape> shapes_;
  std::vector<std::pair<int, int>> ignored_;  // sorted (min, max) pairs
  int num_bodies_ = 0;
};

/// The first colliding pair found (body indices and shape indices).
struct CollisionPair {
  int body_a = -1, body_b = -1;
  int shape_a = -1, shape_b = -1;
};

/// Per-thread query state of a CollisionWorld: body poses, world bounds, FCL request/result state.
/// The world must outlive the state and must not change after the state is created.
class CollisionWorldState {
 public:
  explicit CollisionWorldState(const CollisionWorld& world);
  ~CollisionWorldState();
  CollisionWorldState(CollisionWorldState&&) noexcept;
  CollisionWorldState& operator=(CollisionWorldState&&) noexcept;

  /// Sets X_WB for every body (size must be >= world.num_bodies(); throws bigrasp::Error otherwise)
  /// and updates the world bounds of all shapes.
  void SetPoses(const std::vector<Pose>& X_WB);
  /// Moves one body (cheaper than SetPoses when only e.g. the object moves).
  void SetBodyPose(int body, const Pose& X_WB);

  /// True iff any pair selected by filter collides (touching counts, see the file comment). Pairs
  /// are pre-filtered by their world AABBs. If first is given, it receives the first pair found.
  bool AnyCollision(const CollisionFilter& filter, CollisionPair* first = nullptr) const;
  /// All colliding pairs selected by filter (for diagnostics).
  std::vector<CollisionPair> AllCollisions(const CollisionFilter& filter) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp
