// The fast closing (hand_closing.h, CloseHandFast): link surface samples (and the object's feature
// points, swept backwards) cast as Embree rays along each closing step's chords, with the distance
// bound culling (docs/hand_closing.md "culling"), the coarse-to-fine redo after a hit and the
// contact refinement (RefineContact); its per-thread workspace (HandClosingWorkspace).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "grasp/hand_closing.h"
#include "grasp/hand_closing_internal.h"
#include "raycast/ray_scene.h"

namespace bigrasp {

using namespace hand_closing_internal;

namespace {

// Lowest set bit's index (the finger joint that identifies a link's finger).
int LowestBit(uint64_t bits) { return __builtin_ctzll(bits); }

// Smallest culled ray chord beyond twice the safe step (rad): covers the distance bound's slack
// (~1 mm at 8 cm/rad), so that a near finger usually finds its contact in one chord.
constexpr double kRayChordMin = 0.05;

// Every chord's ray starts kRayLead metres behind the chord's start point: a point that ended the
// last step exactly on the surface (a ray that starts on a surface may miss it) still stops its
// link, at fraction 0. The distance-bound culling adds kRayLead to every reach.
constexpr double kRayLead = 1e-5;

// The chord a -> a + d (length len > 0) up to max_fraction of it against `scene`; the hit's t is
// the distance from a (clamped at 0 for a crossing within kRayLead behind a).
std::optional<RayHit> CastChord(const RayScene& scene, const Vec3& a, const Vec3& d, double len, double max_fraction) {
  auto h = scene.Intersect(a - (kRayLead / len) * d, d, max_fraction * len + kRayLead);
  if (h) h->t = std::max(0.0, h->t - kRayLead);
  return h;
}

}  // namespace

void HandClosingWorkspace::Reserve(const HandModel& hand) {
  state.v.resize(hand.num_finger_joints());
  state.q.resize(hand.num_hand_joints());
  v1.resize(hand.num_finger_joints());
  q1.resize(hand.num_hand_joints());
  X_GK0.resize(hand.num_links());
  X_GK1.resize(hand.num_links());
  stop_links.reserve(hand.num_fingers());
  // A patch holds at most every sample of a link plus the features near it.
  size_t most = 0;
  for (const HandLink& link : hand.links()) most = std::max(most, link.samples_K.size());
  patch.reserve(std::max(patch.capacity(), most + 4096));
  lobe.reserve(std::max(lobe.capacity(), most + 4096));
  hits.resize(hand.num_fingers());
  fine.resize(hand.num_fingers());
  link_ra.resize(hand.num_links());
  link_rb.resize(hand.num_links());
  link_lb.resize(hand.num_links());
  cluster_offset.resize(hand.num_links());
  group_offset.resize(hand.num_links());
  size_t clusters = 0, groups = 0;
  for (const HandLink& link : hand.links()) {
    clusters += link.sample_clusters.size();
    groups += link.sample_groups.size();
  }
  cluster_cache.resize(std::max(cluster_cache.size(), clusters));
  group_cache.resize(std::max(group_cache.size(), groups));
  finger_step.resize(hand.num_fingers());
  finger_free.resize(hand.num_fingers());
}

namespace {

// Object-frame box that holds the link's sample sphere (which holds its samples and mesh vertices,
// hence its mesh) at both ends of a sweep from X_OK0 to X_OK1 (the sweeps are short chords).
Eigen::AlignedBox3d SweptSampleSphereBox(const HandLink& link, const Pose& X_OK0, const Pose& X_OK1) {
  Eigen::AlignedBox3d box(X_OK0 * link.sample_centre_K);
  box.extend(X_OK1 * link.sample_centre_K);
  box.min().array() -= link.sample_radius;
  box.max().array() += link.sample_radius;
  return box;
}

// Largest step (unit finger step) that keeps a point set whose distance from the object is at
// least lb and whose speed is at most `rate` (m per unit step) off the object; 0 if lb <= 0.
double SafeStep(double lb, double rate) {
  if (!(lb > 0.0) || !(rate >= 0.0)) return 0.0;  // (a NaN rate, e.g. inf * 0, is not safe)
  return rate > 0.0 ? lb / rate : std::numeric_limits<double>::infinity();
}

// Bound on the distance of the link's mesh points from its K origin (for its speed bound).
double LinkReach(const HandLink& link) {
  return std::min(link.bounding_radius, link.sample_centre_K.norm() + link.sample_radius);
}

// Safe step (SafeStep) of the link's mesh spheres at X_OK0 (speed bound ra * r + rb).
double MeshSpheresSafeStep(const HandLink& link, const Pose& X_OK0, const DistanceBoundGrid& dist, double ra,
                           double rb) {
  if (link.mesh_spheres.empty()) return 0.0;  // nothing known about this link: never safe
  double safe = std::numeric_limits<double>::infinity();
  for (const HandLink::MeshSphere& ms : link.mesh_spheres) {
    const double d = dist.LowerBound(X_OK0 * ms.centre_K) - ms.radius;
    safe = std::min(safe, SafeStep(d, ra * (ms.centre_K.norm() + ms.radius) + rb));
  }
  return safe;
}

// One link's motion in a closing step, X_OK0 -> X_OK1, for many points: a point p_K starts at
// R0 p + t0 and its chord is M p + u (M = R1 - R0, u = t1 - t0).
struct StepMotion {
  Mat3 R0, M;
  Vec3 t0, u;
  double rot_chord;  ///< 2 sin(theta / 2), theta the rotation angle: |M v| <= rot_chord |v|
  StepMotion(const Pose& X_OK0, const Pose& X_OK1)
      : R0(X_OK0.linear()), M(X_OK1.linear() - X_OK0.linear()), t0(X_OK0.translation()),
        u(X_OK1.translation() - X_OK0.translation()) {
    const double cos_theta = std::clamp(0.5 * ((X_OK1.linear() * R0.transpose()).trace() - 1.0), -1.0, 1.0);
    rot_chord = 2.0 * std::sin(0.5 * std::acos(cos_theta));
  }
};

// False when no sample of a cluster / group (SampleCluster or SampleGroup: sphere (c, r) and
// normal cone (axis n, half-angle b) in K) can cast a ray that hits the object in this step:
//  - leading-side rule for all at once: a sample's chord is d_c (the centre's chord) plus at most
//    rot_chord * r, its normal makes at most b with n, so n_s . d <= |d_c| cos(max(0, a - b)) +
//    rot_chord * r with a = angle(n, d_c); no sample faces its motion if that is <= 0;
//  - reach: the sphere is farther from the object than the longest chord of a point in it,
//    |d_c| + rot_chord * r (distance bound, through the closing's bound cache: the distance is
//    1-Lipschitz, so a bound found earlier at another point minus the distance from there still
//    holds; the grid is looked up again only when that is not enough).
template <typename Spheres>
bool SpheresMayHit(const DistanceBoundGrid& dist, const Spheres& sp, const StepMotion& m,
                   HandClosingWorkspace::BoundCache* cache, uint32_t epoch) {
  const Vec3 d = m.M * sp.centre_K + m.u;
  const double slack = m.rot_chord * sp.radius;
  const double nd = (m.R0 * sp.normal_K).dot(d);
  if (!(nd + slack > 0.0)) {  // nd is a lower bound of the cone's best value: the full test
    const double len = d.norm();
    const double best = nd >= len * sp.cone_cos
                            ? len
                            : nd * sp.cone_cos + std::sqrt(std::max(0.0, len * len - nd * nd)) * sp.cone_sin;
    if (!(best + slack > 0.0)) return false;
  }
  const Vec3 c0 = m.R0 * sp.centre_K + m.t0;
  const double need = sp.radius + d.norm() + slack + kRayLead + 1e-9;
  if (cache->epoch == epoch && cache->lb - (c0 - cache->p).norm() - 1e-9 > need) return false;
  cache->p = c0;
  cache->lb = dist.LowerBound(c0);
  cache->epoch = epoch;
  return !(cache->lb > need);
}

// False when an object feature point at a_K (link frame) provably cannot enter the link along a
// ray of length `reach`: it is farther than that from the link's sample sphere or, with the
// link's distance bound, from its mesh.
bool FeatureMayEnter(const HandLink& link, const Vec3& a_K, double reach) {
  if ((a_K - link.sample_centre_K).norm() - reach > link.sample_radius) return false;
  return !(link.distance_K && Farther(*link.distance_K, a_K, reach));
}

}  // namespace

namespace {

// The object's feature points near the link swept backwards: each one's chord relative to the
// link (frame K, from X_OK0 to X_OK1) is cast against the link mesh up to max_fraction of its length
// (read before every ray, so on_hit may shrink it). on_hit(q_O, hit, d_K, len) is called for every
// feature that enters the link through a face turned against its motion. Features that provably
// cannot reach the link within that length are skipped (FeatureMayEnter).
template <typename OnHit>
void SweepFeatures(const HandLink& link, const Pose& X_OK0, const Pose& X_OK1, const ClosingObject& features,
                   const double& max_fraction, int* queries, OnHit&& on_hit) {
  const Eigen::AlignedBox3d box = SweptSampleSphereBox(link, X_OK0, X_OK1);
  const Pose X_KO0 = X_OK0.inverse(), X_KO1 = X_OK1.inverse();
  const std::vector<Vec3>& fp = features.feature_points();
  features.ForFeaturesNear(box, [&](int idx) {
    const Vec3& q_O = fp[idx];
    const Vec3 a = X_KO0 * q_O;
    const Vec3 d = X_KO1 * q_O - a;
    const double len = d.norm();
    if (len < 1e-12 || !FeatureMayEnter(link, a, max_fraction * len + kRayLead)) return;
    ++*queries;
    const auto h = CastChord(*link.scene_K, a, d, len, max_fraction);
    if (!h || h->normal.dot(d) >= 0.0) return;  // only a point entering the link counts
    on_hit(q_O, *h, d, len);
  });
}

// The contact of a link whose sweep first touches the object at chord fraction f_best: the
// weighted mean of the hit points of every sample / feature ray that hits within the window
// f <= f_best + window (weights f_best + window - f), i.e. of the small patch the link would
// penetrate by about `depth`. A lone first hit would be off by up to the sample spacing.
void RefineContact(const HandLink& link, const Pose& X_OK0, const Pose& X_OK1, const RayScene& object,
                   const ClosingObject* features, double f_best, double window, HandClosingWorkspace* ws, Vec3* p_O,
                   Vec3* n_O, int* queries) {
  const DistanceBoundGrid* dist = features ? features->distance() : nullptr;
  const double f_max = f_best + window;
  std::vector<HandClosingWorkspace::PatchEntry>& entries = ws->patch;
  entries.clear();
  for (size_t s = 0; s < link.samples_K.size(); ++s) {
    const Vec3& p_K = link.samples_K[s];
    const Vec3 a = X_OK0 * p_K;
    const Vec3 d = X_OK1 * p_K - a;
    if ((X_OK0.linear() * link.sample_normals_K[s]).dot(d) <= 0.0) continue;
    const double len = d.norm();
    if (len < 1e-12) continue;
    if (dist && Farther(*dist, a, f_max * len + kRayLead)) continue;  // the ray cannot reach the object
    ++*queries;
    const auto h = CastChord(object, a, d, len, f_max);
    if (!h) continue;
    entries.push_back({h->point, h->normal.dot(d) > 0 ? Vec3(-h->normal) : h->normal, f_max - h->t / len});
  }
  if (features && link.scene_K) {
    SweepFeatures(link, X_OK0, X_OK1, *features, f_max, queries,
                  [&](const Vec3& q_O, const RayHit& h, const Vec3&, double len) {
                    entries.push_back({q_O, -(X_OK0.linear() * h.normal), f_max - h.t / len});
                  });
  }
  if (!HeaviestLobe(entries, &ws->lobe, p_O, n_O)) return;  // keep the first hit
  // The lobe's centre lies off a curved patch: onto the surface along the normal.
  const Vec3 a = *p_O + kContactProjection * *n_O, d = -2.0 * kContactProjection * *n_O;
  ++*queries;
  if (const auto h = object.Intersect(a, d, 2.0 * kContactProjection)) *p_O = h->point;
}

void CloseFastImpl(const HandModel& hand, const RayScene& object, const ClosingObject* features, const Pose& X_OG,
                   HandClosingWorkspace* ws, ClosingResult* result, const HandClosingOptions& options) {
  const int nf = hand.num_finger_joints();
  if (ws->state.v.size() != nf || ws->state.q.size() != hand.num_hand_joints() ||
      static_cast<int>(ws->X_GK0.size()) != hand.num_links() ||
      static_cast<int>(ws->hits.size()) != hand.num_fingers() ||
      static_cast<int>(ws->fine.size()) != hand.num_fingers() ||
      static_cast<int>(ws->link_lb.size()) != hand.num_links()) {
    ws->Reserve(hand);
  }
  result->contacts.clear();
  result->contact_hand_link.clear();
  result->queries = 0;
  const auto& fjs = hand.finger_joints();
  const auto& links = hand.links();
  const FingerDrive drive = hand.drive();
  DriveState& st = ws->state;
  drive.Start(&st);
  VecX& v = st.v;
  VecX& v1 = ws->v1;
  std::fill(ws->fine.begin(), ws->fine.end(), 0.0);
  const int hand_id = static_cast<int>(hand.side());
  const DistanceBoundGrid* dist = features ? features->distance() : nullptr;
  // A new closing (maybe of another hand or object): the bound caches of the last one are stale,
  // and the cache layout follows this hand's clusters and groups (no allocation once large enough).
  {
    int clusters = 0, groups = 0;
    for (int li = 0; li < hand.num_links(); ++li) {
      ws->cluster_offset[li] = clusters;
      ws->group_offset[li] = groups;
      clusters += static_cast<int>(links[li].sample_clusters.size());
      groups += static_cast<int>(links[li].sample_groups.size());
    }
    if (ws->cluster_cache.size() < static_cast<size_t>(clusters)) ws->cluster_cache.resize(clusters);
    if (ws->group_cache.size() < static_cast<size_t>(groups)) ws->group_cache.resize(groups);
  }
  if (++ws->epoch == 0) {
    for (auto& c : ws->cluster_cache) c.epoch = 0;
    for (auto& c : ws->group_cache) c.epoch = 0;
    ws->epoch = 1;
  }

  bool have_X0 = false;
  while (true) {
    const uint64_t active_bits = st.active;
    if (active_bits == 0) break;
    // Hand joints that move in this step (FingerDrive): a link moves iff one of them is on its path.
    const uint64_t moving = drive.MovingJoints(st);
    auto is_active = [&](int i) { return ((active_bits >> i) & 1) != 0; };
    if (!have_X0) hand.LinkPoses(st.q, &ws->X_GK0);
    // Culling (docs/hand_closing.md): a point that moves at most D in a step cannot touch the object
    // if the lower bound of its distance exceeds D. A finger whose moving links all allow a step of
    // at least a fine chord takes that step without any ray (conservative advancement); otherwise it
    // casts a chord sized by that bound (at most the coarse chord) from the samples that can reach
    // the object within it.
    std::fill(ws->finger_free.begin(), ws->finger_free.end(), 0);
    if (dist) {
      for (int f = 0; f < hand.num_fingers(); ++f) ws->finger_step[f] = std::numeric_limits<double>::infinity();
      for (int li : hand.collision_links()) {
        const HandLink& link = links[li];
        if ((link.path_joints & moving) == 0) continue;
        // Speed bound (m per unit step) of a point within r of the K origin: ra * r + rb, over
        // the joints that move (a stopped joint contributes nothing).
        double ra = link.speed_bounded ? 0.0 : std::numeric_limits<double>::infinity(), rb = 0.0;
        for (const HandLink::SpeedTerm& e : link.speed_bound) {
          if ((moving >> e.hand_joint) & 1) {
            ra += e.a;
            rb += e.b;
          }
        }
        ws->link_ra[li] = ra;
        ws->link_rb[li] = rb;
        // The link's sample sphere holds its whole mesh; the clusters only when the link is near.
        const Pose X_OK0 = X_OG * ws->X_GK0[li];
        const double lb = dist->LowerBound(X_OK0 * link.sample_centre_K) - link.sample_radius;
        ws->link_lb[li] = lb;
        double safe = SafeStep(lb, ra * LinkReach(link) + rb);
        if (safe < options.fine_step_rad) safe = std::max(safe, MeshSpheresSafeStep(link, X_OK0, *dist, ra, rb));
        const int f = fjs[LowestBit(link.moved_by)].finger;
        ws->finger_step[f] = std::min(ws->finger_step[f], 0.999 * safe);
      }
      for (int f = 0; f < hand.num_fingers(); ++f) {
        bool revolute = true;
        for (int i : hand.finger(f)) revolute = revolute && !fjs[i].prismatic;
        if (!revolute) {
          ws->finger_step[f] = ws->fine[f] > 0 ? options.fine_step_rad : options.fast_step_rad;
          continue;
        }
        const double safe = ws->finger_step[f];
        if (safe >= options.fine_step_rad) {
          ws->finger_free[f] = 1;
        } else if (ws->fine[f] > 0) {
          ws->finger_step[f] = options.fine_step_rad;
        } else {
          ws->finger_step[f] = std::min(options.fast_step_rad, std::max(options.fine_step_rad, 2.0 * safe + kRayChordMin));
        }
      }
    }
    v1 = v;
    for (int i = 0; i < nf; ++i) {
      if (!is_active(i)) continue;
      const int f = fjs[i].finger;
      const double diff = fjs[i].closed - v[i];
      const double h = dist && !fjs[i].prismatic ? ws->finger_step[f]
                       : ws->fine[f] > 0           ? StepFor(fjs[i], options.fine_step_rad, options.fine_step_m)
                                                   : StepFor(fjs[i], options.fast_step_rad, options.fast_step_m);
      v1[i] = std::abs(diff) <= h ? fjs[i].closed : v[i] + std::copysign(h, diff);
    }
    drive.Evaluate(st, v1, &ws->q1);
    hand.LinkPoses(ws->q1, &ws->X_GK1);
    for (auto& h : ws->hits) h.fraction = 2.0;

    for (int li : hand.collision_links()) {
      const HandLink& link = links[li];
      if ((link.path_joints & moving) == 0) continue;
      const int f = fjs[LowestBit(link.moved_by)].finger;
      if (ws->finger_free[f]) continue;
      const Pose X_OK0 = X_OG * ws->X_GK0[li];
      const Pose X_OK1 = X_OG * ws->X_GK1[li];
      const StepMotion m(X_OK0, X_OK1);
      if (dist && m.rot_chord <= 1.0) {
        // Nothing of the link (mesh) can reach the object in this step: no sample, no feature ray.
        // The bound uses each driver's actual change (rad or m). A feature chord is a straight
        // line in K, not a link point's path: a hit at fraction f of it lies within
        // f B / (1 - rot_chord (1 - f)) <= B of the feature's start only while rot_chord <= 1
        // (the link turns <= 60 deg; closing chords turn it ~0.1 rad).
        double reach = 0.0;
        for (const HandLink::SpeedTerm& e : link.speed_bound) {
          if ((moving >> e.hand_joint) & 1) reach += (e.a * LinkReach(link) + e.b) * std::abs(v1[e.driver] - v[e.driver]);
        }
        if (!link.speed_bounded) reach = std::numeric_limits<double>::infinity();
        if (ws->link_lb[li] > reach + kRayLead) continue;
      }
      HandClosingWorkspace::FingerHit& hit = ws->hits[f];
      double best = std::min(1.0, hit.fraction);
      HandClosingWorkspace::BoundCache* cluster_cache = ws->cluster_cache.data() + ws->cluster_offset[li];
      HandClosingWorkspace::BoundCache* group_cache = ws->group_cache.data() + ws->group_offset[li];
      for (size_t k = 0; k < link.sample_clusters.size(); ++k) {
        const HandLink::SampleCluster& cl = link.sample_clusters[k];
        if (dist && !SpheresMayHit(*dist, cl, m, cluster_cache + k, ws->epoch)) continue;
        for (int g = cl.begin; g < cl.end; ++g) {
          const HandLink::SampleGroup& sg = link.sample_groups[g];
          if (dist && !SpheresMayHit(*dist, sg, m, group_cache + g, ws->epoch)) continue;
          for (int s = sg.begin; s < sg.end; ++s) {
            const Vec3& p_K = link.samples_K[s];
            const Vec3 d = m.M * p_K + m.u;
            // A surface point moving into its own link cannot be the first to touch.
            if ((m.R0 * link.sample_normals_K[s]).dot(d) <= 0.0) continue;
            const double len = d.norm();
            if (len < 1e-12) continue;
            const Vec3 a = m.R0 * p_K + m.t0;
            // The ray (chord) cannot reach an object farther than its length.
            if (dist && Farther(*dist, a, best * len + kRayLead)) continue;
            ++result->queries;
            const auto h = CastChord(object, a, d, len, best);
            if (!h) continue;
            best = h->t / len;
            hit.fraction = best;
            hit.link = li;
            hit.chord_length = len;
            hit.point_O = h->point;
            hit.normal_O = h->normal;
            hit.dir_O = d;
          }
        }
      }
      if (features == nullptr || !link.scene_K) continue;
      SweepFeatures(link, X_OK0, X_OK1, *features, best, &result->queries,
                    [&](const Vec3& q_O, const RayHit& h, const Vec3& d_K, double len) {
                      best = h.t / len;
                      hit.fraction = best;
                      hit.link = li;
                      hit.chord_length = len;
                      hit.point_O = q_O;
                      hit.normal_O = -(X_OK0.linear() * h.normal);
                      hit.dir_O = -(X_OK0.linear() * d_K);
                    });
    }

    bool any_event = false;
    ws->stop_links.clear();
    for (int f = 0; f < hand.num_fingers(); ++f) {
      const HandClosingWorkspace::FingerHit& hit = ws->hits[f];
      const std::vector<int>& ids = hand.finger(f);
      if (hit.fraction > 1.0) {
        for (int i : ids) {
          if (is_active(i)) v[i] = v1[i];
        }
        if (ws->fine[f] > 0) ws->fine[f] -= 1;
        continue;
      }
      any_event = true;
      // (A chord of at most two fine chords is as exact as a fine one: no redo.)
      const bool short_chord = dist && ws->finger_step[f] <= 2.0 * options.fine_step_rad;
      if (ws->fine[f] <= 0 && !short_chord && (options.fine_step_rad < options.fast_step_rad)) {
        // A hit on a coarse chord: the arc bulges outward of its chord, so the true contact comes
        // a little earlier. Back up and redo this part of the motion with fine chords.
        const double fb = std::max(0.0, hit.fraction - 0.3);
        for (int i : ids) {
          if (is_active(i)) v[i] = v[i] + fb * (v1[i] - v[i]);
        }
        ws->fine[f] = std::ceil(2.0 * options.fast_step_rad / options.fine_step_rad);
        continue;
      }
      ws->fine[f] = 0;
      const double fe = std::max(0.0, hit.fraction - options.backoff / hit.chord_length);
      for (int i : ids) {
        if (is_active(i)) v[i] = v[i] + fe * (v1[i] - v[i]);
      }
      ws->stop_links.push_back(hit.link);  // stops its joints once the hand joints are at v
      Contact c;
      c.p_O = hit.point_O;
      c.n_O = hit.normal_O.dot(hit.dir_O) > 0 ? Vec3(-hit.normal_O) : hit.normal_O;
      if (options.contact_depth > 0) {
        RefineContact(links[hit.link], X_OG * ws->X_GK0[hit.link], X_OG * ws->X_GK1[hit.link], object, features,
                      hit.fraction, options.contact_depth / hit.chord_length, ws, &c.p_O, &c.n_O, &result->queries);
      }
      c.hand = hand_id;
      c.link = links[hit.link].link;
      result->contacts.push_back(c);
      result->contact_hand_link.push_back(hit.link);
    }
    // The hand joints follow the actuators (stopped ones hold); then the contacts stop theirs.
    drive.Evaluate(st, v, &st.q);
    for (int li : ws->stop_links) st.stopped |= drive.StopJoints(li);
    drive.UpdateActive(&st);
    if (any_event) {
      have_X0 = false;
    } else {  // every active actuator took its full step: the poses at v are the step's end poses
      std::swap(ws->X_GK0, ws->X_GK1);
      have_X0 = true;
    }
  }
  result->finger_joint_values.resize(nf);
  for (int i = 0; i < nf; ++i) result->finger_joint_values[i] = v[i];
  result->hand_joint_values.resize(hand.num_hand_joints());
  for (int h = 0; h < hand.num_hand_joints(); ++h) result->hand_joint_values[h] = st.q[h];
}

}  // namespace

void CloseHandFast(const HandModel& hand, const RayScene& object, const Pose& X_OG, HandClosingWorkspace* ws,
                   ClosingResult* result, const HandClosingOptions& options) {
  CloseFastImpl(hand, object, nullptr, X_OG, ws, result, options);
}

void CloseHandFast(const HandModel& hand, const ClosingObject& object, const Pose& X_OG, HandClosingWorkspace* ws,
                   ClosingResult* result, const HandClosingOptions& options) {
  CloseFastImpl(hand, object.rays(), &object, X_OG, ws, result, options);
}

ClosingResult CloseHandFast(const HandModel& hand, const RayScene& object, const Pose& X_OG,
                            HandClosingWorkspace* workspace, const HandClosingOptions& options) {
  ClosingResult r;
  CloseHandFast(hand, object, X_OG, workspace, &r, options);
  return r;
}

ClosingResult CloseHandFast(const HandModel& hand, const ClosingObject& object, const Pose& X_OG,
                            HandClosingWorkspace* workspace, const HandClosingOptions& options) {
  ClosingResult r;
  CloseHandFast(hand, object, X_OG, workspace, &r, options);
  return r;
}

}  // namespace bigrasp
