// Checks of a placed hand against the object (hand_closing.h): collision in the open preshape or
// at given hand joint values (HandCollidesOpen, HandCollidesAt; paper Algorithm 1, line 1) and the
// open hand's clearance (OpenHandClearance).
#include <memory>
#include <vector>

#include "collision/collision.h"
#include "grasp/hand_closing.h"
#include "grasp/hand_closing_internal.h"
#include "raycast/ray_scene.h"

namespace bigrasp {

using hand_closing_internal::Farther;

bool HandCollidesAt(const HandModel& hand, const VecX& q_hand, const MeshCollider& object, const Pose& X_OG,
                    const RayScene* inside) {
  std::vector<Pose> X_GK;
  hand.LinkPoses(q_hand, &X_GK);
  for (int li : hand.collision_links()) {
    const HandLink& link = hand.links()[li];
    const Pose X_OF = X_OG * X_GK[li];
    if (object.Intersects(link.mesh_K, X_OF)) return true;
    if (inside) {
      // A generic direction (not axis-aligned) keeps the ray off the edges of box-like meshes.
      const Vec3 dir = Vec3(0.5773, 0.5774, 0.5775).normalized();
      const Vec3 p_O = X_OF * link.mesh_K.vertices[0];
      if (inside->CountCrossings(p_O, dir) % 2 == 1) return true;
    }
  }
  return false;
}

struct OpenHandClearance::Impl {
  const HandModel& hand;
  const ClosingObject& object;
  CollisionGeometry object_geometry;
  std::vector<Pose> X_GK;                 // open hand link poses in G
  std::vector<std::unique_ptr<CollisionGeometry>> links;  // per hand link (collision links only)
  Impl(const HandModel& h, const ClosingObject& o, const TriangleMesh& mesh_O)
      : hand(h), object(o), object_geometry(CollisionGeometry::FromMesh(mesh_O)) {
    h.LinkPosesAtFingers(h.open(), &X_GK);
    links.resize(h.num_links());
    for (int li : h.collision_links()) links[li] = std::make_unique<CollisionGeometry>(CollisionGeometry::FromMesh(h.links()[li].mesh_K));
  }
};

OpenHandClearance::OpenHandClearance(const HandModel& hand, const ClosingObject& object, const TriangleMesh& object_O)
    : impl_(std::make_unique<Impl>(hand, object, object_O)) {}
OpenHandClearance::~OpenHandClearance() = default;
OpenHandClearance::OpenHandClearance(OpenHandClearance&&) noexcept = default;

bool OpenHandClearance::Clear(const Pose& X_OG, double clearance) const {
  const Impl& m = *impl_;
  const DistanceBoundGrid* dist = m.object.distance();
  for (int li : m.hand.collision_links()) {
    const HandLink& link = m.hand.links()[li];
    const Pose X_OK = X_OG * m.X_GK[li];
    if (dist && link.sample_radius > 0 &&
        Farther(*dist, X_OK * link.sample_centre_K, clearance + link.sample_radius))
      continue;  // the link's sphere (which holds its mesh) is provably farther
    if (Distance(*m.links[li], X_OK, m.object_geometry, Pose::Identity()) < clearance) return false;
  }
  return true;
}

bool HandCollidesOpen(const HandModel& hand, const MeshCollider& object, const Pose& X_OG, const RayScene* inside) {
  return HandCollidesAt(hand, hand.JointValues(hand.open()), object, X_OG, inside);
}

}  // namespace bigrasp
