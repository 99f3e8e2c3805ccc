#include "medial/candidates.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>
#include <cmath>
#include <unordered_map>

#include "core/error.h"

namespace bigrasp {
namespace {

// Sign convention for eigenvectors (PCA signs are arbitrary): largest-magnitude component positive.
Vec3 CanonicalSign(const Vec3& v) {
  int i;
  v.cwiseAbs().maxCoeff(&i);
  return v[i] < 0 ? Vec3(-v) : v;
}

struct Classified {
  int type = -1;  // -1 none, 0 axis, 1 rim, 2 plane
  Vec3 e1, e2, cog;
};

}  // namespace

std::vector<GraspCandidate> ComputeCandidates(const MedialAxis& axis, const CandidateOptions& opts,
                                              CandidateStats* stats_out) {
  if (!(opts.rho_axis >= 0) || !(opts.rho_plane >= opts.rho_axis)) {
    Fail("grasp candidates: need 0 <= rho_axis <= rho_plane, got ", opts.rho_axis, ", ", opts.rho_plane);
  }
  if (opts.axis_directions < 1) Fail("grasp candidates: axis_directions must be >= 1, got ", opts.axis_directions);
  if (!(opts.max_radius > 0)) Fail("grasp candidates: max_radius must be > 0, got ", opts.max_radius);
  if (opts.search_radius < 0) Fail("grasp candidates: search_radius must be >= 0, got ", opts.search_radius);
  CandidateStats st;
  st.spheres = static_cast<int>(axis.spheres.size());
  st.search_radius = opts.search_radius > 0 ? opts.search_radius : std::max(opts.max_radius, 4.0 * axis.sample_spacing);
  st.spacing = opts.spacing > 0 ? opts.spacing : (opts.spacing == 0 ? 0.5 * st.search_radius : 0.0);
  const double min_angle = opts.min_object_angle_deg * M_PI / 180.0;

  // Accepted spheres (object angle large enough) and a grid over their centres.
  std::vector<int> accepted;
  for (size_t i = 0; i < axis.spheres.size(); ++i) {
    if (axis.spheres[i].object_angle >= min_angle) accepted.push_back(static_cast<int>(i));
  }
  st.angle_ok = static_cast<int>(accepted.size());
  std::vector<Vec3> centres(accepted.size());
  for (size_t k = 0; k < accepted.size(); ++k) centres[k] = axis.spheres[accepted[k]].p_OS;
  const SphereGrid grid(centres, st.search_radius);

  // Thinning first: per cell of edge `spacing`, the accepted sphere (radius <= max_radius) with the
  // largest object angle (ties: lowest index). Only these representatives are classified; their PCA
  // neighbourhoods use all accepted spheres.
  std::vector<char> keep(accepted.size(), 0);
  {
    std::unordered_map<uint64_t, int> best;
    for (size_t k = 0; k < accepted.size(); ++k) {
      const MedialSphere& s = axis.spheres[accepted[k]];
      if (s.radius > opts.max_radius) {
        ++st.too_thick;
        continue;
      }
      if (st.spacing <= 0) {
        keep[k] = 1;
        continue;
      }
      const Vec3 q = (centres[k] - axis.bounds.min()) / st.spacing;
      // (Unmasked, as always: beyond 2^21 cells per axis, spacing < extent / 2M, keys would overlap.)
      const uint64_t key = PackCellKey21(static_cast<uint64_t>(std::max(0.0, q.x())),
                                         static_cast<uint64_t>(std::max(0.0, q.y())),
                                         static_cast<uint64_t>(std::max(0.0, q.z())));
      auto [it, inserted] = best.emplace(key, static_cast<int>(k));
      if (!inserted && s.object_angle > axis.spheres[accepted[it->second]].object_angle) it->second = static_cast<int>(k);
    }
    for (const auto& [key, k] : best) keep[k] = 1;
  }
  std::vector<Classified> cls(accepted.size());
  tbb::parallel_for(size_t{0}, accepted.size(), [&](size_t k) {
    if (!keep[k]) return;
    const MedialSphere& s = axis.spheres[accepted[k]];
    std::vector<int> nb;
    grid.Within(s.p_OS, st.search_radius, nb);
    if (static_cast<int>(nb.size()) < opts.min_neighbors) return;
    Vec3 mean = Vec3::Zero();
    for (int j : nb) mean += centres[j];
    mean /= static_cast<double>(nb.size());
    Mat3 cov = Mat3::Zero();
    for (int j : nb) {
      const Vec3 d = centres[j] - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(nb.size());
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);  // ascending eigenvalues
    const double l1 = eig.eigenvalues()[2], l2 = eig.eigenvalues()[1];
    if (!(l1 > 0)) return;
    const double rho = l2 / l1;
    Classified& c = cls[k];
    c.e1 = CanonicalSign(eig.eigenvectors().col(2));
    c.e2 = CanonicalSign(eig.eigenvectors().col(1));
    c.cog = mean;
    c.type = rho <= opts.rho_axis ? 0 : (rho <= opts.rho_plane ? 1 : 2);
  });
  for (size_t k = 0; k < accepted.size(); ++k) {
    if (!keep[k]) continue;
    if (cls[k].type < 0) ++st.few_neighbors;
    if (cls[k].type == 0) ++st.axis_spheres;
    if (cls[k].type == 1) ++st.rim_spheres;
    if (cls[k].type == 2) ++st.plane_spheres;
    if (cls[k].type != 0 && cls[k].type != 1) keep[k] = 0;
  }

  std::vector<GraspCandidate> out;
  for (size_t k = 0; k < accepted.size(); ++k) {
    if (!keep[k]) continue;
    const Classified& c = cls[k];
    const MedialSphere& s = axis.spheres[accepted[k]];
    GraspCandidate g;
    g.p_OG = s.p_OS;
    g.sphere = accepted[k];
    g.radius = s.radius;
    std::vector<Vec3> approaches;
    if (c.type == 0) {
      g.type = GraspCandidate::kAxis;
      // Reference perpendicular: e1 x (the coordinate axis least aligned with e1).
      int least;
      c.e1.cwiseAbs().minCoeff(&least);
      const Vec3 u = c.e1.cross(Vec3::Unit(least)).normalized();
      const Vec3 v = c.e1.cross(u);
      for (int d = 0; d < opts.axis_directions; ++d) {
        const double a = 2.0 * M_PI * d / opts.axis_directions;
        approaches.push_back(std::cos(a) * u + std::sin(a) * v);
      }
    } else {
      g.type = GraspCandidate::kPlaneRim;
      const Vec3 v_cog = c.cog - s.p_OS;
      approaches.push_back(c.e2.dot(v_cog) < 0 ? Vec3(-c.e2) : c.e2);
    }
    for (const Vec3& d : approaches) {
      g.approach_O = d;
      g.orientation_O = c.e1;
      out.push_back(g);
      if (opts.flipped) {
        g.orientation_O = -c.e1;
        out.push_back(g);
      }
    }
    const int n = static_cast<int>(approaches.size()) * (opts.flipped ? 2 : 1);
    (c.type == 0 ? st.axis_candidates : st.rim_candidates) += n;
  }
  if (stats_out != nullptr) *stats_out = st;
  return out;
}

std::vector<GraspCandidate> ComputeShellRimCandidates(const TriangleMesh& mesh,
                                                      const std::vector<std::vector<int>>& loops,
                                                      const CandidateOptions& opts, CandidateStats* stats) {
  std::vector<GraspCandidate> out;
  if (!(opts.shell_rim_spacing > 0) || loops.empty()) return out;
  // The one triangle of each open edge.
  std::map<std::pair<int, int>, int> edge_tri;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = edge_tri.find(key);
      if (it == edge_tri.end()) {
        edge_tri.emplace(key, static_cast<int>(i));
      } else {
        it->second = -1;  // used twice: not an open edge
      }
    }
  }
  for (const std::vector<int>& loop : loops) {
    if (stats != nullptr) ++stats->shell_rims;
    double next = 0.5 * opts.shell_rim_spacing, walked = 0.0;
    for (size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      const Vec3 pa = mesh.vertices[a], pb = mesh.vertices[b];
      const double len = (pb - pa).norm();
      const auto it = edge_tri.find(std::make_pair(std::min(a, b), std::max(a, b)));
      if (len <= 0 || it == edge_tri.end() || it->second < 0) {
        walked += len;
        continue;
      }
      const Eigen::Vector3i& t = mesh.triangles[it->second];
      int c = t[0];
      for (int j = 0; j < 3; ++j) {
        if (t[j] != a && t[j] != b) c = t[j];
      }
      const Vec3 e = (pb - pa) / len;
      const Vec3 n = mesh.FaceNormalScaled(it->second);
      if (!(n.norm() > 0)) {
        walked += len;
        continue;
      }
      Vec3 out_dir = e.cross(n).normalized();  // in the tangent plane, perpendicular to the rim
      if ((mesh.vertices[c] - pa).dot(out_dir) > 0) out_dir = -out_dir;
      while (next <= walked + len) {
        GraspCandidate g;
        g.type = GraspCandidate::kPlaneRim;
        g.sphere = -1;
        g.radius = 0.0;
        g.approach_O = -out_dir;
        g.p_OG = pa + (next - walked) * e + opts.shell_rim_depth * g.approach_O;
        g.orientation_O = e;
        out.push_back(g);
        if (opts.flipped) {
          g.orientation_O = -e;
          out.push_back(g);
        }
        next += opts.shell_rim_spacing;
      }
      walked += len;
    }
  }
  if (stats != nullptr) stats->shell_rim_candidates += static_cast<int>(out.size());
  return out;
}

Pose CandidateGraspFrame(const GraspCandidate& c, double standoff, double roll) {
  const Vec3 z = c.approach_O.normalized();
  const Vec3 y = (c.orientation_O - c.orientation_O.dot(z) * z).normalized();
  const Vec3 x = y.cross(z);
  Pose X_OG = Pose::Identity();
  X_OG.linear().col(0) = x;
  X_OG.linear().col(1) = y;
  X_OG.linear().col(2) = z;
  X_OG.translation() = c.p_OG - standoff * z;
  return X_OG * Eigen::AngleAxisd(roll, Vec3::UnitZ());
}

}  // namespace bigrasp
