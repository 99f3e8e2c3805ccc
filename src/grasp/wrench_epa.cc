#include "grasp/wrench_epa.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/QR>

namespace bigrasp {

namespace {

// A facet simplex whose smallest Householder pivot (a height of one vertex over the span of the
// previous ones) is below this fraction of the point scale is too thin for an accurate plane
// (normal error ~1e-16 / kThinFacet); the algorithm then reports kFailed and the caller falls back
// to the full hull. The same bound applies to the interior point's distance from a facet plane.
constexpr double kThinFacet = 1e-9;
// Initial simplex: a point closer than this (relative to the scale) to the affine span of the
// points picked so far adds no dimension. Points that span fewer than 6 dimensions give kFlat.
constexpr double kFlatResidual = 1e-9;
// A facet plane computed by rotation about a ridge must pass this close (relative to the point
// scale) to all 6 of its vertices; a QR plane has ~1e-16 residuals, so this admits a few
// generations of rounding and stays 10x below the plane tolerance kEpaPlaneTolerance.
constexpr double kPlaneResidual = 1e-13;

using Facet = EpaWorkspace::Facet;
using HeapEntry = EpaWorkspace::HeapEntry;

struct HeapGreater {
  bool operator()(const HeapEntry& a, const HeapEntry& b) const { return a.offset > b.offset; }
};

// Plane through points[v[0..6)], outward (away from `interior`). False if the simplex is too thin
// or the interior point lies (numerically) on the plane.
bool FacetPlane(const Vec6* points, const int* v, const Vec6& interior, double scale, Vec6* normal,
                double* offset) {
  Eigen::Matrix<double, 6, 5> a;
  const Vec6& o = points[v[5]];
  for (int k = 0; k < 5; ++k) a.col(k) = points[v[k]] - o;
  const Eigen::HouseholderQR<Eigen::Matrix<double, 6, 5>> qr(a);
  const auto& r = qr.matrixQR();
  for (int k = 0; k < 5; ++k)
    if (!(std::abs(r(k, k)) > kThinFacet * scale)) return false;
  Vec6 n = qr.householderQ() * Vec6::Unit(5);
  n.normalize();
  double d = 0.0;
  for (int k = 0; k < 6; ++k) d += n.dot(points[v[k]]);
  d /= 6.0;
  const double side = n.dot(interior) - d;  // must be clearly negative after orientation
  if (!(std::abs(side) > kThinFacet * scale)) return false;
  if (side > 0) {
    n = -n;
    d = -d;
  }
  *normal = n;
  *offset = d;
  return true;
}

// Plane of a new facet = ridge (the 5 vertices shared by a visible facet V and a hidden neighbour N)
// + apex s, by rotating about the ridge: every hyperplane containing the ridge has a normal in
// span(n_V, n_N), and the one through s is n = alpha n_N - beta n_V with alpha = n_V.s - d_V > 0,
// beta = n_N.s - d_N <= tol (6 multiply-adds instead of a QR). Its accuracy is checked on all 6
// vertices; if the check fails (a very sharp ridge amplifies the parents' rounding), the caller
// falls back to FacetPlane.
bool RotatedPlane(const Vec6* points, const int* v, const Facet& vis, const Facet& hidden, const Vec6& apex,
                  const Vec6& interior, double scale, Vec6* normal, double* offset) {
  const double alpha = vis.normal.dot(apex) - vis.offset;
  const double beta = hidden.normal.dot(apex) - hidden.offset;
  Vec6 n = alpha * hidden.normal - beta * vis.normal;
  const double len = n.norm();
  if (!(len > 1e-3 * (std::abs(alpha) + std::abs(beta)))) return false;
  n /= len;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, d = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double x = n.dot(points[v[k]]);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    d += x;
  }
  if (!(hi - lo <= kPlaneResidual * scale)) return false;
  d /= 6.0;
  if (!(n.dot(interior) - d < -kThinFacet * scale)) return false;
  *normal = n;
  *offset = d;
  return true;
}

uint64_t RidgeKey(const int* sorted5, int skip) {
  uint64_t key = 0;
  for (int k = 0; k < 5; ++k)
    if (k != skip) key = (key << 16) | static_cast<uint64_t>(sorted5[k]);
  return key;
}

// Picks 7 affinely independent points spanning a large simplex (greedy: farthest from the affine
// span of the points picked so far). False if the points span fewer than 6 dimensions.
bool InitialSimplex(const Vec6* points, int count, double scale, int* simplex) {
  Vec6 mean = Vec6::Zero();
  for (int i = 0; i < count; ++i) mean += points[i];
  mean /= count;
  int first = 0;
  double best = -1;
  for (int i = 0; i < count; ++i) {
    const double d = (points[i] - mean).squaredNorm();
    if (d > best) best = d, first = i;
  }
  simplex[0] = first;
  const Vec6& o = points[first];
  Mat6 basis;  // orthonormal columns 0..k-1 span the differences picked so far
  for (int k = 0; k < 6; ++k) {
    int pick = -1;
    double pick_norm = -1;
    Vec6 pick_residual = Vec6::Zero();
    for (int i = 0; i < count; ++i) {
      Vec6 r = points[i] - o;
      for (int j = 0; j < k; ++j) r -= basis.col(j) * basis.col(j).dot(r);
      const double len = r.norm();
      if (len > pick_norm) pick_norm = len, pick = i, pick_residual = r;
    }
    if (!(pick_norm > kFlatResidual * scale)) return false;
    Vec6 q = pick_residual / pick_norm;
    for (int j = 0; j < k; ++j) q -= basis.col(j) * basis.col(j).dot(q);  // re-orthogonalise
    basis.col(k) = q.normalized();
    simplex[k + 1] = pick;
  }
  return true;
}

}  // namespace

EpaResult ComputeEpsilonExpandingPolytope(const Vec6* points, int count, double margin, EpaWorkspace* ws,
                                          int max_facets) {
  EpaResult result;
  if (count < 7) {
    result.status = EpaStatus::kFlat;
    return result;
  }
  if (count >= 65536) return result;  // ridge keys pack 16-bit indices
  double scale = 0.0;
  for (int i = 0; i < count; ++i) {
    if (!points[i].allFinite()) return result;
    scale = std::max(scale, points[i].norm());
  }
  if (!(scale > 0.0)) {
    result.status = EpaStatus::kFlat;
    return result;
  }
  const double tol = kEpaPlaneTolerance * scale;

  int simplex[7];
  if (!InitialSimplex(points, count, scale, simplex)) {
    result.status = EpaStatus::kFlat;
    return result;
  }
  Vec6 interior = Vec6::Zero();
  for (int k = 0; k < 7; ++k) interior += points[simplex[k]];
  interior /= 7.0;

  std::vector<Facet>& facets = ws->facets;
  std::vector<HeapEntry>& heap = ws->heap;
  facets.clear();
  heap.clear();
  ws->is_vertex.assign(count, 0);
  for (int k = 0; k < 7; ++k) ws->is_vertex[simplex[k]] = 1;

  // The simplex's facet f omits simplex vertex f; the facet across its vertex simplex[m] is facet m.
  for (int f = 0; f < 7; ++f) {
    Facet facet;
    for (int k = 0, j = 0; k < 7; ++k) {
      if (k == f) continue;
      facet.v[j] = simplex[k];
      facet.nb[j] = k;
      ++j;
    }
    if (!FacetPlane(points, facet.v, interior, scale, &facet.normal, &facet.offset)) return result;
    facet.alive = true;
    facets.push_back(facet);
    heap.push_back({facet.offset, f});
  }
  std::make_heap(heap.begin(), heap.end(), HeapGreater());
  if (ws->visit_stamp.size() < facets.size()) ws->visit_stamp.resize(facets.size(), 0);
  result.vertices = 7;

  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), HeapGreater());
    const int f = heap.back().facet;
    heap.pop_back();
    if (!facets[f].alive) continue;
    ++result.iterations;

    // Support point of the facet's outward normal.
    const Vec6 n = facets[f].normal;
    const double d = facets[f].offset;
    int s = 0;
    double h = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < count; ++i) {
      const double v = n.dot(points[i]);
      if (v > h) h = v, s = i;
    }
    result.facets_created = static_cast<int>(facets.size());
    if (h <= margin) {  // the half-space n.x <= h <= margin holds every point
      result.status = EpaStatus::kNotForceClosure;
      return result;
    }
    if (h - d <= tol) {  // this facet's plane supports the whole set: it is the nearest facet
      if (d > margin) {
        result.status = EpaStatus::kForceClosure;
        result.epsilon = d;
      } else {
        result.status = EpaStatus::kNotForceClosure;
      }
      return result;
    }
    if (ws->is_vertex[s]) return result;  // a vertex beyond its own polytope's facet: inconsistent
    ws->is_vertex[s] = 1;
    ++result.vertices;

    // Facets that see s (connected region grown from f) and the horizon ridges around them.
    const uint64_t visible_mark = 2 * (++ws->round), hidden_mark = visible_mark + 1;
    std::vector<uint64_t>& stamp = ws->visit_stamp;
    ws->visible.clear();
    ws->horizon.clear();
    ws->stack.clear();
    ws->stack.push_back(f);
    stamp[f] = visible_mark;
    ws->visible.push_back(f);
    while (!ws->stack.empty()) {
      const int g = ws->stack.back();
      ws->stack.pop_back();
      for (int j = 0; j < 6; ++j) {
        const int nb = facets[g].nb[j];
        if (stamp[nb] == visible_mark) continue;
        if (stamp[nb] != hidden_mark) {
          if (facets[nb].normal.dot(points[s]) - facets[nb].offset > tol) {
            stamp[nb] = visible_mark;
            ws->visible.push_back(nb);
            ws->stack.push_back(nb);
            continue;
          }
          stamp[nb] = hidden_mark;
        }
        ws->horizon.push_back({g, j});
      }
    }

    // New facets: each horizon ridge joined with s. Their mutual neighbours share 4 ridge vertices
    // (plus s); they are matched through a hash of the sorted 4 vertex indices.
    const int horizon_count = static_cast<int>(ws->horizon.size());
    if (static_cast<int>(facets.size()) + horizon_count > max_facets) return result;
    size_t hash_size = 64;
    while (hash_size < static_cast<size_t>(horizon_count) * 10) hash_size *= 2;
    if (ws->hash.size() < hash_size) ws->hash.assign(hash_size, {0, 0, 0, 0});
    const size_t hash_mask = hash_size - 1;
    const uint32_t hash_stamp = ++ws->hash_round;
    if (hash_stamp == 0) {  // wrapped around: clear and restart the stamps
      std::fill(ws->hash.begin(), ws->hash.end(), EpaWorkspace::HashEntry{0, 0, 0, 0});
      ws->hash_round = 1;
    }
    const uint32_t live_stamp = ws->hash_round;
    const int first_new = static_cast<int>(facets.size());
    if (facets.capacity() < facets.size() + horizon_count)
      facets.reserve(std::max(facets.size() + horizon_count, 2 * facets.capacity()));
    int matches = 0;
    for (const EpaWorkspace::Horizon& hz : ws->horizon) {
      const Facet& vis = facets[hz.visible];
      const int other = vis.nb[hz.slot];
      Facet facet;
      for (int k = 0, j = 0; k < 6; ++k)
        if (k != hz.slot) facet.v[j++] = vis.v[k];
      std::sort(facet.v, facet.v + 5);
      facet.v[5] = s;
      facet.nb[5] = other;
      if (!RotatedPlane(points, facet.v, vis, facets[other], points[s], interior, scale, &facet.normal,
                        &facet.offset)) {
        ++ws->qr_planes;
        if (!FacetPlane(points, facet.v, interior, scale, &facet.normal, &facet.offset)) return result;
      }
      facet.alive = true;
      const int id = static_cast<int>(facets.size());
      int* back = std::find(facets[other].nb, facets[other].nb + 6, hz.visible);
      if (back == facets[other].nb + 6) return result;
      *back = id;
      for (int m = 0; m < 5; ++m) {
        facet.nb[m] = -1;
        const uint64_t key = RidgeKey(facet.v, m);
        size_t slot = (key * 0x9E3779B97F4A7C15ull) >> 40 & hash_mask;
        while (true) {
          EpaWorkspace::HashEntry& e = ws->hash[slot];
          if (e.stamp != live_stamp) {  // empty: wait for the partner
            e = {key, live_stamp, id, m};
            break;
          }
          if (e.key == key && e.facet >= 0) {
            facet.nb[m] = e.facet;
            facets[e.facet].nb[e.slot] = id;
            e.facet = -1;  // consumed: a third facet on this ridge is an error (caught below)
            ++matches;
            break;
          }
          slot = (slot + 1) & hash_mask;
        }
      }
      facets.push_back(facet);
    }
    if (2 * matches != 5 * horizon_count) return result;  // horizon is not a closed 4-manifold
    for (int g : ws->visible) facets[g].alive = false;
    if (stamp.size() < facets.size()) stamp.resize(std::max(facets.size(), 2 * stamp.size()), 0);
    for (int id = first_new; id < static_cast<int>(facets.size()); ++id) {
      heap.push_back({facets[id].offset, id});
      std::push_heap(heap.begin(), heap.end(), HeapGreater());
    }
  }
  return result;  // unreachable for a consistent polytope
}

}  // namespace bigrasp
