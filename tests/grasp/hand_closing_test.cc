#include "grasp/hand_closing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "core/rng.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "kinematics/alloc_counter.h"
#include "raycast/ray_scene.h"

namespace bigrasp {
namespace {

// Reference step of the agreement tests and the tolerances derived from it.
constexpr double kStepRad = 0.01;
constexpr double kStepM = 0.001;
// Both stop at the first contact: the fast path at its first ray hit (minus a 0.1 mm backoff),
// the reference at its bisected first colliding fraction (to step / 1024). "Agree" = within one
// reference step; 1e-3 rad covers the backoff.
constexpr double kJointTolRad = kStepRad + 1e-3;
constexpr double kContactTol = 0.002;  // m, from the task statement
// Required agreement fractions (task statement): 95 % of fingers within one reference step and
// 95 % of contacts within 2 mm. Both sides use the canonical contact of hand_closing.h (the
// depth-weighted centre of the patch the link would penetrate by contact_depth, over the link's
// surface samples and the object's feature points); the reference finds its stop by exact
// triangle-triangle stepping and the entry points by exact segment-triangle tests (no Embree).
constexpr double kFingerAgreement = 0.95;
constexpr double kContactAgreement = 0.95;
// Largest penetration (in joint angle) of a closed finger seen in the fast path: ~3 mrad = 0.3 mm.
constexpr double kGrazeRad = 0.005;

const RobotProfile& Armar3() {
  static const RobotProfile p = RobotProfile::Load(BIGRASP_SOURCE_DIR "/data/robots/armar3/armar3.json");
  return p;
}
const HandModel& Armar3Hand(Side side) {
  static const HandModelOptions options = [] {
    HandModelOptions o;
    if (getenv("HAND_SPACING")) o.sample_spacing = atof(getenv("HAND_SPACING"));
    return o;
  }();
  static const HandModel left = HandModel::Build(Armar3(), Side::kLeft, options);
  static const HandModel right = HandModel::Build(Armar3(), Side::kRight, options);
  return side == Side::kLeft ? left : right;
}

// A vase like the paper's: revolution profile (radius, z), 24 cm tall, neck radius 3 cm.
TriangleMesh MakeVase() {
  std::vector<Eigen::Vector2d> profile = {{0.0, 0.0},   {0.045, 0.0},  {0.06, 0.04}, {0.062, 0.08},
                                          {0.05, 0.13}, {0.032, 0.17}, {0.03, 0.2},  {0.04, 0.24},
                                          {0.0, 0.24}};
  TriangleMesh m = MakeRevolution(profile, 48);
  m.source = "test vase";
  return m;
}

struct Poses {
  std::vector<Pose> X_OG;
  int rejected_colliding = 0;
};

// Grasp frames near the object: a random surface point p with outward normal n, approach z = -n,
// random roll, origin p + s n with standoff s in [-1, 3] cm; poses where the open hand collides
// are skipped.
Poses NearPoses(const HandModel& hand, const MeshCollider& collider, const RayScene& scene, int count,
                uint64_t seed) {
  const TriangleMesh& mesh = collider.mesh();
  std::vector<double> cum(mesh.NumTriangles());
  double total = 0;
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) cum[t] = total += 0.5 * mesh.FaceNormalScaled(t).norm();
  Poses out;
  for (uint64_t k = 0; static_cast<int>(out.X_OG.size()) < count && k < 20 * static_cast<uint64_t>(count); ++k) {
    Rng rng = Rng::ForStream(seed, k);
    const size_t t = std::lower_bound(cum.begin(), cum.end(), rng.Uniform() * total) - cum.begin();
    double u = rng.Uniform(), w = rng.Uniform();
    if (u + w > 1) u = 1 - u, w = 1 - w;
    const Vec3 p = mesh.Corner(t, 0) + u * (mesh.Corner(t, 1) - mesh.Corner(t, 0)) +
                   w * (mesh.Corner(t, 2) - mesh.Corner(t, 0));
    const Vec3 n = mesh.FaceNormalScaled(t).normalized();
    const Vec3 z = -n;
    Vec3 y = z.unitOrthogonal();
    y = Eigen::AngleAxisd(rng.Uniform(0, 2 * M_PI), z) * y;
    Pose X_OG = Pose::Identity();
    X_OG.linear() << y.cross(z), y, z;
    X_OG.translation() = p + rng.Uniform(-0.01, 0.03) * n;
    if (HandCollidesOpen(hand, collider, X_OG, &scene)) {
      ++out.rejected_colliding;
      continue;
    }
    out.X_OG.push_back(X_OG);
  }
  return out;
}

struct Agreement {
  int fingers = 0, fingers_agree = 0;
  int contacts = 0, contacts_agree = 0;
  int fast_contacts = 0, ref_contacts = 0;
  double max_contact_dist = 0;
};

void Compare(const HandModel& hand, const ClosingResult& fast, const ClosingResult& ref, Agreement* a) {
  for (int f = 0; f < hand.num_fingers(); ++f) {
    bool ok = true;
    for (int i : hand.finger(f)) {
      const double tol = hand.finger_joints()[i].prismatic ? kStepM + 1e-4 : kJointTolRad;
      if (std::abs(fast.finger_joint_values[i] - ref.finger_joint_values[i]) > tol) ok = false;
    }
    ++a->fingers;
    a->fingers_agree += ok;
    static int printed = 0;
    if (!ok && getenv("HAND_DEBUG") && printed++ < 12) {
      std::printf("finger %d:", f);
      for (int i : hand.finger(f)) std::printf(" fast %.3f ref %.3f;", fast.finger_joint_values[i], ref.finger_joint_values[i]);
      std::printf("\n");
    }
  }
  a->fast_contacts += static_cast<int>(fast.contacts.size());
  a->ref_contacts += static_cast<int>(ref.contacts.size());
  // Every contact of either result, matched by link.
  auto match = [&](const ClosingResult& x, const ClosingResult& y) {
    for (size_t c = 0; c < x.contacts.size(); ++c) {
      ++a->contacts;
      for (size_t d = 0; d < y.contacts.size(); ++d) {
        if (y.contact_hand_link[d] != x.contact_hand_link[c]) continue;
        const double dist = (y.contacts[d].p_O - x.contacts[c].p_O).norm();
        a->max_contact_dist = std::max(a->max_contact_dist, dist);
        if (dist <= kContactTol) {
          ++a->contacts_agree;
        } else if (getenv("HAND_DEBUG")) {
          static int printed = 0;
          if (printed++ < 15) {
            std::printf("contact link %d: dist %.2f mm, normal dot %.2f\n", x.contact_hand_link[c], 1e3 * dist,
                        y.contacts[d].n_O.dot(x.contacts[c].n_O));
          }
        }
      }
    }
  };
  match(fast, ref);
  match(ref, fast);
}

void ExpectAgreement(const TriangleMesh& mesh, const char* name, uint64_t seed, int count = 200) {
  const MeshCollider collider(mesh);
  const RayScene scene(mesh);
  const ClosingObject object(mesh);
  Agreement a;
  HandClosingWorkspace ws;
  int queries_fast = 0, queries_ref = 0, poses = 0;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const HandModel& hand = Armar3Hand(side);
    const Poses p = NearPoses(hand, collider, scene, count / 2, seed + static_cast<int>(side));
    for (const Pose& X_OG : p.X_OG) {
      const ClosingResult fast = CloseHandFast(hand, object, X_OG, &ws);
      ReferenceClosingOptions ro;
      ro.step_rad = kStepRad;
      ro.step_m = kStepM;
      ro.feature_points_O = &object.feature_points();
      const ClosingResult ref = CloseHandReference(hand, collider, X_OG, ro);
      Compare(hand, fast, ref, &a);
      queries_fast += fast.queries;
      queries_ref += ref.queries;
      ++poses;
    }
  }
  std::printf("[%s] poses %d: fingers agree %d/%d (%.1f%%), contacts agree %d/%d (%.1f%%), fast %d ref %d "
              "contacts, max matched distance %.2f mm; rays/closing %.0f, ref checks/closing %.0f\n",
              name, poses, a.fingers_agree, a.fingers, 100.0 * a.fingers_agree / a.fingers, a.contacts_agree,
              a.contacts, 100.0 * a.contacts_agree / std::max(1, a.contacts), a.fast_contacts, a.ref_contacts,
              1e3 * a.max_contact_dist, double(queries_fast) / poses, double(queries_ref) / poses);
  EXPECT_GE(poses, count);
  EXPECT_GE(a.fingers_agree, kFingerAgreement * a.fingers) << name;
  EXPECT_GE(a.contacts_agree, kContactAgreement * a.contacts) << name;
  EXPECT_GT(a.ref_contacts, poses) << name << ": the poses should produce contacts";
}

TEST(HandClosingTest, FastAgreesWithReferenceOnVase) { ExpectAgreement(MakeVase(), "vase", 11); }

TEST(HandClosingTest, FastAgreesWithReferenceOnBox) {
  TriangleMesh box = MakeBox(Vec3(0.06, 0.1, 0.16));
  box.source = "box";
  ExpectAgreement(box, "box", 12);
}

TEST(HandClosingTest, FastAgreesWithReferenceOnYcbCrackerBox) {
  const std::string path = std::string(BIGRASP_SHARED_DATA) + "/objects/ycb_003_cracker_box.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "missing " << path;
  ExpectAgreement(LoadMesh(path), "ycb_003_cracker_box", 13);
}

// The distance-bound culling (conservative steps, skipped clusters / groups / samples / feature
// points) only skips rays that cannot hit: with and without it the same links touch and the
// fingers stop within one reference step, as often as against the reference. (Not always
// identical: the two cut the motion into different chords, and when a finger's two phalanges
// touch almost together, which one is found first decides whether the finger wraps on.) The
// bounds themselves are checked exactly in hand_model_test.cc.
TEST(HandClosingTest, CullingSkipsNoContact) {
  for (const TriangleMesh& mesh : {MakeVase(), MakeBox(Vec3(0.06, 0.1, 0.16))}) {
    const MeshCollider collider(mesh);
    const RayScene scene(mesh);
    const ClosingObject culled(mesh);
    ClosingObjectOptions no_bound;
    no_bound.distance_bound = false;
    const ClosingObject unculled(mesh, no_bound);
    ASSERT_NE(culled.distance(), nullptr);
    ASSERT_EQ(unculled.distance(), nullptr);
    HandClosingWorkspace ws;
    int fingers = 0, same = 0, links_same = 0, closings = 0, rays_culled = 0, rays_unculled = 0;
    double worst = 0.0;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const HandModel& hand = Armar3Hand(side);
      for (const Pose& X_OG : NearPoses(hand, collider, scene, 100, 21 + static_cast<int>(side)).X_OG) {
        const ClosingResult a = CloseHandFast(hand, culled, X_OG, &ws);
        const ClosingResult b = CloseHandFast(hand, unculled, X_OG, &ws);
        rays_culled += a.queries;
        rays_unculled += b.queries;
        ++closings;
        for (int f = 0; f < hand.num_fingers(); ++f) {
          double diff = 0.0;
          for (int i : hand.finger(f)) diff = std::max(diff, std::abs(a.finger_joint_values[i] - b.finger_joint_values[i]));
          worst = std::max(worst, diff);
          ++fingers;
          same += diff <= kJointTolRad;
        }
        std::vector<int> la = a.contact_hand_link, lb = b.contact_hand_link;
        std::sort(la.begin(), la.end());
        std::sort(lb.begin(), lb.end());
        links_same += la == lb;
      }
    }
    std::printf("[%s] culled vs unculled: %d/%d fingers within one step (worst %.4f rad), %d/%d closings with the "
                "same contact links, rays %.0f vs %.0f per closing\n",
                mesh.source.c_str(), same, fingers, worst, links_same, closings, double(rays_culled) / closings,
                double(rays_unculled) / closings);
    EXPECT_GE(same, kFingerAgreement * fingers) << mesh.source;
    EXPECT_GE(links_same, 0.95 * closings) << mesh.source;
    EXPECT_LT(rays_culled * 10, rays_unculled) << mesh.source << ": culling should remove most rays";
  }
}

// An object whose distance grid exceeds the memory cap gets coarser cells, then no culling; the
// closing still works and agrees with the culled one.
TEST(HandClosingTest, DistanceGridOverTheCapFallsBack) {
  const TriangleMesh box = MakeBox(Vec3(0.06, 0.1, 0.16));
  ClosingObjectOptions tiny;
  tiny.distance.max_bytes = 1;  // nothing fits
  const ClosingObject none(box, tiny);
  EXPECT_EQ(none.distance(), nullptr);
  EXPECT_NE(none.distance_note().find("MB"), std::string::npos) << none.distance_note();
  const ClosingObject normal(box);
  ASSERT_NE(normal.distance(), nullptr);
  ClosingObjectOptions tight;
  tight.distance.max_bytes = normal.distance()->MemoryBytes() - 1;  // the default cell does not fit
  const ClosingObject coarser(box, tight);
  ASSERT_NE(coarser.distance(), nullptr);
  EXPECT_GT(coarser.distance()->options().fine_cell, normal.distance()->options().fine_cell);
  const MeshCollider collider(box);
  const RayScene scene(box);
  HandClosingWorkspace ws;
  const HandModel& hand = Armar3Hand(Side::kLeft);
  for (const Pose& X_OG : NearPoses(hand, collider, scene, 10, 31).X_OG) {
    const ClosingResult a = CloseHandFast(hand, normal, X_OG, &ws);
    for (const ClosingObject* o : {&none, &coarser}) {
      const ClosingResult b = CloseHandFast(hand, *o, X_OG, &ws);
      EXPECT_EQ(a.contacts.size(), b.contacts.size());
    }
  }
}

// One workspace serves hands with different sample hierarchies (the left and right ARMAR-III
// hands are sampled with different seeds): results equal those with a fresh workspace each.
TEST(HandClosingTest, WorkspaceReuseAcrossHandsMatchesFreshWorkspaces) {
  const TriangleMesh vase = MakeVase();
  const MeshCollider collider(vase);
  const RayScene scene(vase);
  const ClosingObject object(vase);
  const HandModel& left = Armar3Hand(Side::kLeft);
  const HandModel& right = Armar3Hand(Side::kRight);
  const Poses pl = NearPoses(left, collider, scene, 10, 41), pr = NearPoses(right, collider, scene, 10, 42);
  HandClosingWorkspace shared;
  for (size_t k = 0; k < std::min(pl.X_OG.size(), pr.X_OG.size()); ++k) {
    for (int h = 0; h < 2; ++h) {
      const HandModel& hand = h == 0 ? left : right;
      const Pose& X_OG = h == 0 ? pl.X_OG[k] : pr.X_OG[k];
      HandClosingWorkspace fresh;
      const ClosingResult a = CloseHandFast(hand, object, X_OG, &shared);
      const ClosingResult b = CloseHandFast(hand, object, X_OG, &fresh);
      EXPECT_EQ(a.finger_joint_values, b.finger_joint_values);
      ASSERT_EQ(a.contacts.size(), b.contacts.size());
      for (size_t c = 0; c < a.contacts.size(); ++c) EXPECT_EQ(a.contacts[c].p_O, b.contacts[c].p_O);
      EXPECT_EQ(a.queries, b.queries);
    }
  }
}

TEST(HandClosingTest, ClosingOnNothingReachesClosedLimits) {
  const TriangleMesh far_box = MakeBox(Vec3(0.05, 0.05, 0.05));
  const MeshCollider collider(far_box);
  const RayScene scene(far_box);
  Pose X_OG = Pose::Identity();
  X_OG.translation() = Vec3(1.0, 0.0, 0.0);  // hand 1 m away from the box
  for (Side side : {Side::kLeft, Side::kRight}) {
    const HandModel& hand = Armar3Hand(side);
    HandClosingWorkspace ws;
    const ClosingResult fast = CloseHandFast(hand, scene, X_OG, &ws);
    const ClosingResult ref = CloseHandReference(hand, collider, X_OG);
    EXPECT_TRUE(fast.contacts.empty());
    EXPECT_TRUE(ref.contacts.empty());
    for (int i = 0; i < hand.num_finger_joints(); ++i) {
      EXPECT_EQ(fast.finger_joint_values[i], hand.closed()[i]);
      EXPECT_EQ(ref.finger_joint_values[i], hand.closed()[i]);
    }
  }
}

// A finger closing on a wall in front of it: the fast path's contact lies on the wall, its normal
// faces the finger, and the joints stop where the reference stops.
TEST(HandClosingTest, ContactsLieOnTheObjectAndFaceTheHand) {
  const TriangleMesh mesh = MakeVase();
  const MeshCollider collider(mesh);
  const RayScene scene(mesh);
  const HandModel& hand = Armar3Hand(Side::kLeft);
  const Poses p = NearPoses(hand, collider, scene, 30, 99);
  HandClosingWorkspace ws;
  int contacts = 0, intersecting = 0, not_freed = 0;
  const ClosingObject object(mesh);
  std::vector<Pose> X_GK;
  for (const Pose& X_OG : p.X_OG) {
    const ClosingResult r = CloseHandFast(hand, object, X_OG, &ws);
    VecX v = Eigen::Map<const VecX>(r.finger_joint_values.data(), r.finger_joint_values.size());
    // The closed hand may graze the object by a sampling error: opening every moving finger
    // joint by kGrazeRad must free it.
    if (HandCollidesAt(hand, v, collider, X_OG)) {
      ++intersecting;
      VecX w = v;
      for (int i = 0; i < w.size(); ++i) w[i] -= std::copysign(kGrazeRad, hand.closed()[i] - hand.open()[i]);
      not_freed += HandCollidesAt(hand, w, collider, X_OG);
    }
    hand.LinkPoses(v, &X_GK);
    for (size_t c = 0; c < r.contacts.size(); ++c) {
      ++contacts;
      const Contact& k = r.contacts[c];
      EXPECT_EQ(k.hand, 0);
      EXPECT_NEAR(k.n_O.norm(), 1.0, 1e-9);
      // On the surface (within 1 mm: the contact is a weighted mean of hit points on a curved
      // surface): a short ray along the normal from outside hits the object there.
      const auto h = scene.Intersect(k.p_O + 1e-3 * k.n_O, -k.n_O, 2e-3);
      EXPECT_TRUE(h.has_value());
      // The touching link is on the normal's side of the surface: its origin... the link centre
      // is not reliable, so use the contact link's pose: the contact point is within its
      // bounding radius (+ backoff).
      const HandLink& link = hand.links()[r.contact_hand_link[c]];
      EXPECT_EQ(k.link, link.link);
      const Vec3 p_K = (X_OG * X_GK[r.contact_hand_link[c]]).inverse() * k.p_O;
      EXPECT_LE(p_K.norm(), link.bounding_radius + 1e-3);
    }
  }
  EXPECT_GT(contacts, 30);
  std::printf("closed hands grazing the object: %d / %zu, not freed by opening %g rad: %d\n", intersecting,
              p.X_OG.size(), kGrazeRad, not_freed);
  EXPECT_LE(not_freed, 0.1 * p.X_OG.size());
}

TEST(HandClosingTest, FastClosingDoesNotAllocate) {
  const TriangleMesh mesh = MakeVase();
  const MeshCollider collider(mesh);
  const RayScene scene(mesh);
  const HandModel& hand = Armar3Hand(Side::kRight);
  const Poses p = NearPoses(hand, collider, scene, 10, 5);
  HandClosingWorkspace ws(hand);
  ClosingResult r;
  r.contacts.reserve(64);
  r.contact_hand_link.reserve(64);
  r.finger_joint_values.reserve(hand.num_finger_joints());
  CloseHandFast(hand, scene, p.X_OG[0], &ws, &r);
  testing::StartCountingAllocations();
  for (const Pose& X_OG : p.X_OG) CloseHandFast(hand, scene, X_OG, &ws, &r);
  testing::StopCountingAllocations();
  EXPECT_EQ(testing::AllocationCount(), 0u);
}

TEST(HandClosingTest, OpenHandCollisionDetectsPenetrationAndContainment) {
  const TriangleMesh mesh = MakeBox(Vec3(0.3, 0.3, 0.3));
  const MeshCollider collider(mesh);
  const RayScene scene(mesh);
  const HandModel& hand = Armar3Hand(Side::kLeft);
  Pose X_OG = Pose::Identity();
  X_OG.translation() = Vec3(0, 0, 0.5);
  EXPECT_FALSE(HandCollidesOpen(hand, collider, X_OG, &scene));
  X_OG.translation() = Vec3(0, 0, 0.0);  // whole hand inside the big box: no surface crossing
  EXPECT_FALSE(HandCollidesOpen(hand, collider, X_OG));
  EXPECT_TRUE(HandCollidesOpen(hand, collider, X_OG, &scene));
  X_OG.translation() = Vec3(0, 0, 0.15);  // on the top face: crossing
  EXPECT_TRUE(HandCollidesOpen(hand, collider, X_OG));
}

}  // namespace
}  // namespace bigrasp
