// The reference closing (hand_closing.h, CloseHandReference): stepwise closing with an exact
// mesh-mesh intersection test at every step, bisection of the stopping step and the canonical
// contact from exactly followed sample and feature paths (or the legacy crossing-mean contact).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "collision/collision.h"
#include "core/error.h"
#include "grasp/hand_closing.h"
#include "grasp/hand_closing_internal.h"

namespace bigrasp {

using namespace hand_closing_internal;

namespace {

// Brute-force first crossing of segment a-b (frame K) with the triangles of mesh_K whose normal
// faces against the motion (entering the link): smallest s in [0, 1] and that triangle's unit normal.
bool FirstEntryIntoLink(const TriangleMesh& mesh_K, const Vec3& a, const Vec3& b, double* s, Vec3* n_K) {
  double best = 2.0;
  for (size_t t = 0; t < mesh_K.NumTriangles(); ++t) {
    const Vec3 n = mesh_K.FaceNormalScaled(t);
    if (n.dot(b - a) >= 0.0) continue;
    double u;
    if (SegmentCrossesTriangle(a, b, mesh_K.Corner(t, 0), mesh_K.Corner(t, 1), mesh_K.Corner(t, 2), &u) && u < best) {
      best = u;
      *n_K = n.normalized();
    }
  }
  if (best > 1.0) return false;
  *s = best;
  return true;
}

// The canonical contact of link li (header of CloseHandReference), following the sample and
// feature paths exactly from the finger configuration config(s_start). config(s, &q) gives the
// hand joint values at step fraction s. Returns false if nothing enters within s_start + 2.
template <typename Config>
bool CanonicalContactReference(const HandModel& hand, int li, const Config& config, double s_start,
                               const MeshCollider& object, const Pose& X_OG, const ReferenceClosingOptions& options,
                               Contact* contact) {
  const HandLink& link = hand.links()[li];
  const TriangleMesh& obj = object.mesh();
  constexpr double kSub = 1.0 / 8.0;
  constexpr double kSearch = 2.0;
  const size_t ns = link.samples_K.size();
  std::vector<unsigned char> done(ns, 0);
  std::vector<int> near_features;
  if (options.feature_points_O) {
    // Features that can come within reach of the link over the search range.
    VecX v0;
    std::vector<Pose> X_GK;
    config(s_start, &v0);
    hand.LinkPoses(v0, &X_GK);
    const Vec3 c0 = (X_OG * X_GK[li]).translation();
    config(s_start + kSearch, &v0);
    hand.LinkPoses(v0, &X_GK);
    const Vec3 c1 = (X_OG * X_GK[li]).translation();
    const double reach = link.bounding_radius + (c1 - c0).norm() + 1e-3;
    const std::vector<Vec3>& fp = *options.feature_points_O;
    for (size_t i = 0; i < fp.size(); ++i) {
      if ((fp[i] - c0).norm() <= reach) near_features.push_back(static_cast<int>(i));
    }
  }
  std::vector<unsigned char> feature_done(near_features.size(), 0);
  struct Entry {
    double s;
    Vec3 p_O, n_O;
  };
  std::vector<Entry> entries;
  double s_first = std::numeric_limits<double>::infinity(), window = 0.0;
  VecX va, vb;
  std::vector<Pose> X_GKa, X_GKb;
  for (double s = s_start; s < s_start + kSearch && s < s_first + window; s += kSub) {
    config(s, &va);
    config(s + kSub, &vb);
    hand.LinkPoses(va, &X_GKa);
    hand.LinkPoses(vb, &X_GKb);
    const Pose A = X_OG * X_GKa[li], B = X_OG * X_GKb[li];
    auto record = [&](double sk, const Vec3& p_O, const Vec3& n_O, double speed) {
      entries.push_back({sk, p_O, n_O});
      if (sk < s_first) {
        s_first = sk;
        window = speed > 1e-15 ? options.contact_depth / speed : 0.0;
      }
    };
    for (size_t k = 0; k < ns; ++k) {
      if (done[k]) continue;
      const Vec3 a = A * link.samples_K[k], b = B * link.samples_K[k];
      if ((A.linear() * link.sample_normals_K[k]).dot(b - a) <= 0.0) continue;
      double u;
      int tri;
      if (!object.FirstSegmentHit(a, b, &u, &tri)) continue;
      done[k] = 1;
      Vec3 n = obj.FaceNormalScaled(tri).normalized();
      if (n.dot(b - a) > 0) n = -n;
      record(s + u * kSub, a + u * (b - a), n, (b - a).norm() / kSub);
    }
    if (options.feature_points_O) {
      const Pose A_inv = A.inverse(), B_inv = B.inverse();
      for (size_t j = 0; j < near_features.size(); ++j) {
        if (feature_done[j]) continue;
        const Vec3& q_O = (*options.feature_points_O)[near_features[j]];
        const Vec3 a = A_inv * q_O, b = B_inv * q_O;
        double u;
        Vec3 n_K;
        if (!FirstEntryIntoLink(link.mesh_K, a, b, &u, &n_K)) continue;
        feature_done[j] = 1;
        record(s + u * kSub, q_O, -(A.linear() * n_K), (b - a).norm() / kSub);
      }
    }
  }
  if (entries.empty()) return false;
  std::vector<HandClosingWorkspace::PatchEntry> patch;
  for (const Entry& e : entries) {
    const double w = s_first + window - e.s;
    if (w >= 0.0) patch.push_back({e.p_O, e.n_O, w});
  }
  std::vector<int> scratch;
  Vec3 p, nrm;
  if (!HeaviestLobe(patch, &scratch, &p, &nrm)) {
    // contact_depth 0 (or a lone entry at the window's end): the first entry itself.
    const auto first = std::min_element(entries.begin(), entries.end(),
                                        [](const Entry& x, const Entry& y) { return x.s < y.s; });
    contact->p_O = first->p_O;
    contact->n_O = first->n_O;
    return true;
  }
  contact->p_O = p;
  contact->n_O = nrm;
  // As the fast path: onto the surface along the normal.
  double u;
  int tri;
  const Vec3 a = contact->p_O + kContactProjection * contact->n_O, b = contact->p_O - kContactProjection * contact->n_O;
  if (object.FirstSegmentHit(a, b, &u, &tri)) contact->p_O = a + u * (b - a);
  return true;
}

}  // namespace

ClosingResult CloseHandReference(const HandModel& hand, const MeshCollider& object, const Pose& X_OG,
                                 double step_rad, double step_m, double contact_depth) {
  ReferenceClosingOptions options;
  options.step_rad = step_rad;
  options.step_m = step_m;
  options.contact_depth = contact_depth;
  return CloseHandReference(hand, object, X_OG, options);
}

ClosingResult CloseHandReference(const HandModel& hand, const MeshCollider& object, const Pose& X_OG,
                                 const ReferenceClosingOptions& options) {
  const double step_rad = options.step_rad, step_m = options.step_m;
  BIGRASP_CHECK(step_rad > 0 && step_m > 0, "closing steps must be positive");
  const int nf = hand.num_finger_joints();
  const auto& fjs = hand.finger_joints();
  const auto& links = hand.links();
  const FingerDrive drive = hand.drive();
  DriveState st;
  drive.Start(&st);
  VecX& v = st.v;
  struct LinkContact {
    bool valid = false;
    Contact contact;
  };
  std::vector<LinkContact> link_contact(links.size());
  std::vector<Pose> X_GK, X_GK_lo;
  std::vector<Vec3> points;
  std::vector<int> tris;
  ClosingResult result;
  const TriangleMesh& obj = object.mesh();

  std::vector<int> stop_links;
  VecX v_try(nf), q_try;
  while (st.active != 0) {
    const uint64_t active_bits = st.active;
    const uint64_t moving = drive.MovingJoints(st);
    // One step of every moving actuator (all fingers step together; fingers are independent).
    v_try = v;
    for (int i = 0; i < nf; ++i) {
      if (!((active_bits >> i) & 1)) continue;
      const double diff = fjs[i].closed - v[i];
      const double h = StepFor(fjs[i], step_rad, step_m);
      v_try[i] = std::abs(diff) <= h ? fjs[i].closed : v[i] + std::copysign(h, diff);
    }
    drive.Evaluate(st, v_try, &q_try);
    hand.LinkPoses(q_try, &X_GK);
    stop_links.clear();
    for (int f = 0; f < hand.num_fingers(); ++f) {
      uint64_t finger_bits = 0;
      for (int i : hand.finger(f)) finger_bits |= uint64_t{1} << i;
      if ((finger_bits & active_bits) == 0) continue;
      // The hand joint values at fraction s of this finger's step (other fingers at their start).
      auto config = [&](double s, VecX* out_q) {
        VecX vs = v;
        for (int i : hand.finger(f)) {
          if ((active_bits >> i) & 1) vs[i] = v[i] + s * (v_try[i] - v[i]);
        }
        drive.Evaluate(st, vs, out_q);
      };
      // Links of this finger that move in this step and now intersect the object: each one's first
      // colliding fraction by bisection; the earliest stops (as in the fast path: the others
      // move on and find their contact in a later step).
      bool hit_any = false;
      double free_fraction = 1.0;  // last collision-free fraction of this step (bisected)
      int first_link = -1;
      double first_hi = 1.0;
      for (int li : hand.collision_links()) {
        const HandLink& link = links[li];
        if ((link.moved_by & finger_bits) == 0 || (link.path_joints & moving) == 0) continue;
        ++result.queries;
        if (!object.Intersects(link.mesh_K, X_OG * X_GK[li])) continue;
        hit_any = true;
        double lo = 0.0, hi = 1.0;
        VecX q_mid;
        std::vector<Pose> X_mid;
        for (int b = 0; b < 10; ++b) {
          const double mid = 0.5 * (lo + hi);
          config(mid, &q_mid);
          hand.LinkPoses(q_mid, &X_mid);
          ++result.queries;
          if (object.Intersects(link.mesh_K, X_OG * X_mid[li])) {
            hi = mid;
          } else {
            lo = mid;
          }
        }
        if (first_link < 0 || lo < free_fraction) {
          free_fraction = lo;
          first_hi = hi;
          first_link = li;
        }
      }
      if (hit_any) {
        const int li = first_link;
        const HandLink& link = links[li];
        const double lo = free_fraction, hi = first_hi;
        stop_links.push_back(li);
        VecX q_mid;
        std::vector<Pose> X_mid;
        LinkContact& lc = link_contact[li];
        if (!options.crossing_mean_contact &&
            CanonicalContactReference(hand, li, config, lo, object, X_OG, options, &lc.contact)) {
          lc.valid = true;
          lc.contact.hand = static_cast<int>(hand.side());
          lc.contact.link = link.link;
        } else {
          config(hi, &q_mid);
          hand.LinkPoses(q_mid, &X_mid);
          hand.LinkPoses(st.q, &X_GK_lo);
          const Pose X_OF_hi = X_OG * X_mid[li];
          const Pose X_OF_lo = X_OG * X_GK_lo[li];
          points.clear();
          tris.clear();
          object.CrossingPoints(link.mesh_K, X_OF_hi, &points, &tris);
          if (!points.empty()) {
            Vec3 mean = Vec3::Zero();
            for (const Vec3& p : points) mean += p;
            mean /= static_cast<double>(points.size());
            size_t nearest = 0;
            for (size_t k = 1; k < points.size(); ++k) {
              if ((points[k] - mean).squaredNorm() < (points[nearest] - mean).squaredNorm()) nearest = k;
            }
            Vec3 n = obj.FaceNormalScaled(tris[nearest]).normalized();
            const Vec3 p_F = X_OF_hi.inverse() * mean;
            const Vec3 motion = X_OF_hi * p_F - X_OF_lo * p_F;
            if (n.dot(motion) > 0) n = -n;
            lc.valid = true;
            lc.contact.p_O = mean;
            lc.contact.n_O = n;
            lc.contact.hand = static_cast<int>(hand.side());
            lc.contact.link = link.link;
          }
        }
      }
      if (hit_any) {
        // The finger's actuators advance to the bisected first-contact fraction; the joints the
        // contacts stop stop there, the others go on with the next step.
        for (int i : hand.finger(f)) {
          if ((active_bits >> i) & 1) v[i] = v[i] + free_fraction * (v_try[i] - v[i]);
        }
        continue;
      }
      for (int i : hand.finger(f)) {
        if ((active_bits >> i) & 1) v[i] = v_try[i];
      }
      // A link that moved on without touching has no contact (any earlier one is stale).
      for (size_t li = 0; li < links.size(); ++li) {
        if ((links[li].moved_by & finger_bits) != 0 && (links[li].path_joints & moving) != 0)
          link_contact[li].valid = false;
      }
    }
    drive.Evaluate(st, v, &st.q);
    for (int li : stop_links) st.stopped |= drive.StopJoints(li);
    drive.UpdateActive(&st);
  }
  for (size_t li = 0; li < links.size(); ++li) {
    if (!link_contact[li].valid) continue;
    result.contacts.push_back(link_contact[li].contact);
    result.contact_hand_link.push_back(static_cast<int>(li));
  }
  result.finger_joint_values.assign(v.data(), v.data() + nf);
  result.hand_joint_values.assign(st.q.data(), st.q.data() + hand.num_hand_joints());
  return result;
}

}  // namespace bigrasp
