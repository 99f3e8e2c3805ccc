#include "grasp/palm_candidates.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

#include "grasp/hand_closing.h"
#include "grasp/hand_collision.h"
#include "grasp/hand_model.h"
#include "raycast/ray_scene.h"

namespace bigrasp {
namespace {

struct SurfacePoint {
  Vec3 p;
  Vec3 n;  // unit, by the triangle's winding
};

// Points spread over every triangle: the centroids of an n x n subdivision (n from the longest edge
// and `spacing`), deterministic.
std::vector<SurfacePoint> GridSurfacePoints(const TriangleMesh& mesh, double spacing) {
  std::vector<SurfacePoint> out;
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    const Vec3 a = mesh.Corner(t, 0), b = mesh.Corner(t, 1), c = mesh.Corner(t, 2);
    const Vec3 nn = mesh.FaceNormalScaled(t);
    if (!(nn.norm() > 1e-18)) continue;
    const Vec3 n = nn.normalized();
    const double edge = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int k = std::max(1, static_cast<int>(std::ceil(edge / spacing)));
    for (int i = 0; i < k; ++i) {
      for (int j = 0; i + j < k; ++j) {
        // Upward sub-triangle (i, j) centroid, and the downward one next to it.
        const double u = (i + 1.0 / 3.0) / k, v = (j + 1.0 / 3.0) / k;
        out.push_back({a + u * (b - a) + v * (c - a), n});
        if (i + j + 1 < k) {
          const double u2 = (i + 2.0 / 3.0) / k, v2 = (j + 2.0 / 3.0) / k;
          out.push_back({a + u2 * (b - a) + v2 * (c - a), n});
        }
      }
    }
  }
  return out;
}

using CellKey = std::tuple<int64_t, int64_t, int64_t>;
CellKey CellOf(const Vec3& p, double cell) {
  return {static_cast<int64_t>(std::floor(p.x() / cell)), static_cast<int64_t>(std::floor(p.y() / cell)),
          static_cast<int64_t>(std::floor(p.z() / cell))};
}

// A tangent of n that does not depend on the point: the object's x (or y, near-parallel) axis
// projected onto the tangent plane.
Vec3 FixedTangent(const Vec3& n) {
  Vec3 e = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (e - e.dot(n) * n).normalized();
}

}  // namespace

std::vector<GraspCandidate> ComputePalmCandidates(const TriangleMesh& mesh, const RayScene& scene,
                                                  const PalmCandidateOptions& o, PalmCandidateStats* stats) {
  PalmCandidateStats st;
  std::vector<GraspCandidate> out;
  if (!o.enabled || mesh.NumTriangles() == 0) {
    if (stats) *stats = st;
    return out;
  }
  // Dense points for the flatness test; the candidate points are one per spacing cell of them.
  const double fine = std::min(o.spacing, o.flat_radius) / 4.0;
  std::vector<SurfacePoint> pts = GridSurfacePoints(mesh, fine);
  // Outward normals: the winding may be inward (or mixed, on scans): a point's normal points out
  // when the ray along it from just outside crosses the surface an even number of times.
  const double eps = 1e-5;
  for (auto& sp : pts) {
    const int crossings = scene.CountCrossings(sp.p + eps * sp.n, sp.n);
    if (crossings % 2 == 1) sp.n = -sp.n;
  }
  // flat_radius cells -> point indices, keyed by the exact cell (an XOR hash used to merge cells,
  // e.g. (x,-1,-1) and (x,1,1), so the 27-cell loop below counted their points twice).
  std::map<CellKey, std::vector<int>> grid;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) grid[CellOf(pts[i].p, o.flat_radius)].push_back(i);
  // One representative per spacing cell: the point nearest the cell centre (deterministic).
  std::map<CellKey, int> reps;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    const CellKey k = CellOf(pts[i].p, o.spacing);
    const Vec3 centre((std::get<0>(k) + 0.5) * o.spacing, (std::get<1>(k) + 0.5) * o.spacing,
                      (std::get<2>(k) + 0.5) * o.spacing);
    auto it = reps.find(k);
    if (it == reps.end() || (pts[i].p - centre).squaredNorm() < (pts[it->second].p - centre).squaredNorm())
      reps[k] = i;
  }
  const double cos_flat = std::cos(o.flat_angle_deg * M_PI / 180.0);
  const double cos_cone = std::cos(std::atan(o.mu));
  // A filled disc holds about pi r^2 / (area per fine point) points; an edge leaves about half.
  const double area_per_point = fine * fine / 2.0;  // two sub-triangles of side fine per fine^2
  const double full_disc = M_PI * o.flat_radius * o.flat_radius / area_per_point;
  std::vector<int> chosen;
  for (const auto& [cell, i] : reps) {
    ++st.points;
    const SurfacePoint& sp = pts[i];
    // Flat and filled over the palm's disc.
    std::vector<int> disc;
    bool flat = true;
    const CellKey c0 = CellOf(sp.p, o.flat_radius);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const CellKey c{std::get<0>(c0) + dx, std::get<1>(c0) + dy, std::get<2>(c0) + dz};
          const auto it = grid.find(c);
          if (it == grid.end()) continue;
          for (int j : it->second) {
            const Vec3 d = pts[j].p - sp.p;
            if (d.squaredNorm() > o.flat_radius * o.flat_radius) continue;
            if (std::abs(d.dot(sp.n)) > 0.5 * o.flat_radius) continue;  // another wall nearby, not this face
            disc.push_back(j);
            if (pts[j].n.dot(sp.n) < cos_flat) flat = false;
          }
        }
    const int in_disc = static_cast<int>(disc.size());
    if (in_disc < 0.7 * full_disc) continue;
    if (!flat && o.line_contacts) {
      // Curved across, straight along (a bottle's side): the direction v in which the normals turn
      // most; along t = n x v the surface must be flat and filled over the disc's diameter.
      Mat3 cov = Mat3::Zero();
      for (int j : disc) cov += (pts[j].n - sp.n) * (pts[j].n - sp.n).transpose();
      const Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
      const Vec3 v = es.eigenvectors().col(2);
      const Vec3 t = sp.n.cross(v).normalized();
      const double strip = 2.0 * fine;
      int in_strip = 0;
      bool straight = true;
      for (int j : disc) {
        const Vec3 d = pts[j].p - sp.p;
        if (std::abs(d.dot(sp.n.cross(t))) > strip) continue;
        ++in_strip;
        straight = straight && pts[j].n.dot(sp.n) >= cos_flat;
      }
      const double full_strip = 2.0 * o.flat_radius * 2.0 * strip / area_per_point;
      flat = straight && in_strip >= 0.7 * full_strip;
    }
    if (!flat) continue;
    ++st.flat;
    // The opposing wall: where the ray into the object leaves it.
    const auto hit = scene.Intersect(sp.p - eps * sp.n, -sp.n, o.max_width + eps);
    if (!hit) continue;
    const double width = hit->t + eps;
    if (width < o.min_width || width > o.max_width) continue;
    Vec3 nq = hit->normal;
    if (nq.dot(-sp.n) < 0) nq = -nq;  // outward at the exit: along the ray
    if (nq.dot(-sp.n) < cos_cone) continue;
    ++st.opposed;
    chosen.push_back(i);
  }
  if (static_cast<int>(chosen.size()) * o.directions > o.max_candidates) {
    // Keep an even subset: every k-th point in cell order.
    const int keep = std::max(1, o.max_candidates / std::max(1, o.directions));
    std::vector<int> sub;
    for (int j = 0; j < keep; ++j) sub.push_back(chosen[static_cast<size_t>(j) * chosen.size() / keep]);
    chosen.swap(sub);
  }
  for (int i : chosen) {
    const SurfacePoint& sp = pts[i];
    const Vec3 t0 = FixedTangent(sp.n);
    for (int d = 0; d < o.directions; ++d) {
      const double a = 2.0 * M_PI * d / o.directions;
      GraspCandidate c;
      c.type = GraspCandidate::kPalm;
      c.p_OG = sp.p;
      c.approach_O = -sp.n;
      c.orientation_O = (Eigen::AngleAxisd(a, sp.n) * t0).normalized();
      c.radius = 0;
      out.push_back(c);
    }
  }
  st.candidates = static_cast<int>(out.size());
  if (stats) *stats = st;
  return out;
}

PalmSurface PalmSurface::Of(const HandModel& hand, double spacing) {
  PalmSurface s;
  std::vector<Pose> X_GK;
  hand.LinkPosesAtFingers(hand.open(), &X_GK);
  for (int li : hand.collision_links()) {
    const HandLink& link = hand.links()[li];
    if (link.parent == -1) {
      for (const SurfacePoint& sp : GridSurfacePoints(link.mesh_K, spacing)) {
        if ((X_GK[li].linear() * sp.n).z() <= 0) continue;  // faces away from the motion
        s.palm_G.push_back(X_GK[li] * sp.p);
        s.palm_link.push_back(li);
      }
      for (const Vec3& v : link.mesh_K.vertices) {
        s.palm_G.push_back(X_GK[li] * v);
        s.palm_link.push_back(li);
      }
    } else {
      for (size_t k = 0; k < link.samples_K.size(); ++k) {
        if (k < link.sample_normals_K.size() && (X_GK[li].linear() * link.sample_normals_K[k]).z() <= 0) continue;
        s.finger_G.push_back(X_GK[li] * link.samples_K[k]);
        s.finger_link.push_back(li);
      }
      for (const Vec3& v : link.mesh_K.vertices) {
        s.finger_G.push_back(X_GK[li] * v);
        s.finger_link.push_back(li);
      }
    }
  }
  return s;
}

PalmPlacement PlacePalm(const HandModel& hand, const PalmSurface& palm, const RayScene& object,
                        const MeshCollider& collider, const GraspCandidate& c, double roll,
                        const PalmPlacementOptions& o) {
  PalmPlacement r;
  auto fail = [&r](const char* why) {
    r.why = why;
    return r;
  };
  if (palm.empty()) return fail("no palm");
  // Every point of the open hand: the palm's and the fingers'.
  std::vector<Vec3> pts_G = palm.palm_G;
  std::vector<int> pts_link = palm.palm_link;
  pts_G.insert(pts_G.end(), palm.finger_G.begin(), palm.finger_G.end());
  pts_link.insert(pts_link.end(), palm.finger_link.begin(), palm.finger_link.end());
  // Start well outside: the GCP backed off by the hand's size, then slide along the approach a.
  double reach = 0;
  for (const Vec3& p : pts_G) reach = std::max(reach, p.norm());
  const double s0 = reach + 0.02;
  const Pose X_OG0 = CandidateGraspFrame(c, s0, roll);  // the start, well outside
  const Vec3 a = X_OG0.linear().col(2);
  const double tmax = 2 * s0 + 0.05;
  double t_first = 1e30;
  std::vector<double> t(pts_G.size(), 1e30);
  std::vector<RayHit> hits(pts_G.size());
  for (size_t i = 0; i < pts_G.size(); ++i) {
    const auto h = object.Intersect(X_OG0 * pts_G[i], a, tmax);
    if (!h) continue;
    t[i] = h->t;
    hits[i] = *h;
    t_first = std::min(t_first, h->t);
  }
  if (!(t_first < 1e29)) return fail("hand misses");
  const double move = t_first - o.gap;
  r.X_OG = CandidateGraspFrame(c, s0 - move, roll);
  // Patch: hand points within gap + patch_depth of the surface after the move.
  std::vector<int> patch;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] <= t_first + o.patch_depth) patch.push_back(static_cast<int>(i));
  // Principal axes of the patch in the plane normal to a.
  const Vec3 u0 = X_OG0.linear().col(0), v0 = X_OG0.linear().col(1);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> uv;
  for (int i : patch) {
    const Vec3 q = hits[i].point;
    uv.emplace_back(q.dot(u0), q.dot(v0));
    mean += uv.back();
  }
  mean /= static_cast<double>(uv.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& w : uv) cov += (w - mean) * (w - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d ax[2] = {es.eigenvectors().col(1), es.eigenvectors().col(0)};  // major, minor
  int ext[4] = {0, 0, 0, 0};  // argmin/argmax along major, minor
  double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
  for (size_t k = 0; k < uv.size(); ++k) {
    for (int d = 0; d < 2; ++d) {
      const double x = (uv[k] - mean).dot(ax[d]);
      if (x < lo[d]) lo[d] = x, ext[2 * d] = static_cast<int>(k);
      if (x > hi[d]) hi[d] = x, ext[2 * d + 1] = static_cast<int>(k);
    }
  }
  r.patch_extent[0] = hi[0] - lo[0];
  r.patch_extent[1] = hi[1] - lo[1];
  if (r.patch_extent[0] < o.min_patch) return fail("small patch");
  // Exact: no link of the open hand crosses the object (the rays only sample the surfaces).
  if (HandCollidesOpen(hand, collider, r.X_OG, &object)) return fail("hand penetrates");
  const int n_ext = r.patch_extent[1] >= 0.25 * o.min_patch ? 4 : 2;  // a line patch: its two ends
  std::vector<int> picked;
  for (int e = 0; e < n_ext; ++e)
    if (std::find(picked.begin(), picked.end(), ext[e]) == picked.end()) picked.push_back(ext[e]);
  for (int k : picked) {
    const int i = patch[static_cast<size_t>(k)];
    Contact ct;
    ct.p_O = hits[i].point;
    Vec3 n = hits[i].normal;
    if (n.dot(a) > 0) n = -n;  // outward: against the approach
    ct.n_O = n.normalized();
    ct.hand = 0;
    ct.link = hand.links()[pts_link[i]].link;
    r.contacts.push_back(ct);
    r.contact_hand_link.push_back(pts_link[i]);
  }
  r.ok = true;
  return r;
}

}  // namespace bigrasp
