#include "medial/medial_axis.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numeric>
#include <tuple>


#include "core/error.h"
#include "core/rng.h"
#include "geometry/mesh_analysis.h"
#include "geometry/winding_number.h"

namespace bigrasp {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using Cb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;

// |cos| of the angle between (centre - sample) and the sample's normal needed for a clear vote.
constexpr double kVoteMargin = 0.5;
// Spheres smaller than kSmallRadiusFactor sample spacings must be clearly tangent at all four samples
// (|cos| >= kSmallSphereCos) and are dropped otherwise, without a winding query: they come from flat
// Delaunay cells that cut through the surface between nearby samples (noise with random object
// angles, not medial). A true inscribed sphere of radius r meets the surface within ~spacing / r rad
// of its normal, so those pass.
constexpr double kSmallRadiusFactor = 3.0;
constexpr double kSmallSphereCos = 0.8;
// A part counts as closed for the normal vote when at most this fraction of its edges is defective.
constexpr double kDefectFraction = 0.002;

struct Cell {
  std::array<int, 4> ids;  // sorted sample indices
};

}  // namespace

namespace {
std::vector<Vec3> SampleSurfaceImpl(const TriangleMesh& mesh, int num, uint64_t seed, std::vector<int>* tri_out) {
  std::vector<double> cdf(mesh.triangles.size());
  double total = 0.0;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    total += 0.5 * mesh.FaceNormalScaled(i).norm();
    cdf[i] = total;
  }
  if (!(total > 0)) Fail("sample surface of '", mesh.source, "': mesh has no area");
  std::vector<Vec3> out(std::max(0, num));
  if (tri_out != nullptr) tri_out->assign(out.size(), 0);
  tbb::parallel_for(0, num, [&](int i) {
    Rng rng = Rng::ForStream(seed, static_cast<uint64_t>(i));
    const double u = rng.Uniform() * total;
    size_t t = static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    if (t >= cdf.size()) t = cdf.size() - 1;
    if (tri_out != nullptr) (*tri_out)[i] = static_cast<int>(t);
    double a = rng.Uniform(), b = rng.Uniform();
    if (a + b > 1.0) {
      a = 1.0 - a;
      b = 1.0 - b;
    }
    out[i] = mesh.Corner(t, 0) + a * (mesh.Corner(t, 1) - mesh.Corner(t, 0)) + b * (mesh.Corner(t, 2) - mesh.Corner(t, 0));
  });
  return out;
}
}  // namespace

std::vector<Vec3> SampleSurface(const TriangleMesh& mesh, int num, uint64_t seed) {
  return SampleSurfaceImpl(mesh, num, seed, nullptr);
}

MedialAxis ComputeMedialAxis(const TriangleMesh& mesh, const MedialOptions& opts, uint64_t seed) {
  const std::string what = "medial axis of '" + mesh.source + "'";
  if (opts.num_samples < 8) Fail(what, ": num_samples must be >= 8, got ", opts.num_samples);
  MedialAxis axis;
  axis.bounds = mesh.Bounds();
  double area = 0.0;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) area += 0.5 * mesh.FaceNormalScaled(i).norm();
  if (!(area > 0)) Fail(what, ": mesh has no area");
  axis.sample_spacing = std::sqrt(area / opts.num_samples);

  const WindingNumber winding(mesh);
  std::vector<int> raw_tri;
  std::vector<Vec3> raw = SampleSurfaceImpl(mesh, opts.num_samples, seed, &raw_tri);
  std::vector<Vec3> unit_normal(mesh.triangles.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Vec3 n = mesh.FaceNormalScaled(i);
    unit_normal[i] = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  }
  // Buried samples: a sample on part A is buried when the other parts' winding number there is >= 1
  // (buried_threshold - 0.5 from its own surface); one winding tree per part, only parts whose box
  // contains the sample are evaluated, so single-part meshes cost nothing.
  std::vector<char> keep(raw.size(), 1);
  int num_parts = 0;
  const std::vector<int> part = TrianglePartIds(mesh, &num_parts);
  if (opts.buried_threshold > 0 && num_parts > 1) {
    std::vector<TriangleMesh> parts(num_parts);
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      parts[part[i]].triangles.push_back(mesh.triangles[i]);
    }
    std::vector<WindingNumber> part_winding;
    std::vector<Eigen::AlignedBox3d> part_box(num_parts);
    for (int k = 0; k < num_parts; ++k) {
      parts[k].vertices = mesh.vertices;  // shared indices; unused vertices are harmless
      for (const auto& t : parts[k].triangles) {
        for (int c = 0; c < 3; ++c) part_box[k].extend(mesh.vertices[t[c]]);
      }
      part_winding.emplace_back(parts[k]);
    }
    tbb::parallel_for(size_t{0}, raw.size(), [&](size_t i) {
      const int own = part[raw_tri[i]];
      double w = 0.5;
      for (int k = 0; k < num_parts; ++k) {
        if (k != own && part_box[k].contains(raw[i])) w += part_winding[k].Evaluate(raw[i]);
      }
      keep[i] = w < opts.buried_threshold;
    });
  }
  // Parts that are (nearly) closed: at most kDefectFraction of their edges open or non-manifold, so
  // that the local normal vote is trustworthy there. On open parts (sheets, open rims) one side of
  // the surface is not "inside" although its normals say so; only the winding number decides there.
  std::vector<char> part_closed(num_parts, 0);
  {
    std::vector<std::tuple<int, int, int>> edges;  // (min, max, part)
    edges.reserve(3 * mesh.triangles.size());
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      const auto& t = mesh.triangles[i];
      for (int k = 0; k < 3; ++k) edges.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]), part[i]);
    }
    std::sort(edges.begin(), edges.end());
    std::vector<int> part_edges(num_parts, 0), part_defects(num_parts, 0);
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && std::get<0>(edges[j]) == std::get<0>(edges[i]) &&
             std::get<1>(edges[j]) == std::get<1>(edges[i])) {
        ++j;
      }
      const int pk = std::get<2>(edges[i]);
      ++part_edges[pk];
      if (j - i != 2) ++part_defects[pk];
      i = j;
    }
    for (int k = 0; k < num_parts; ++k) part_closed[k] = part_defects[k] <= kDefectFraction * part_edges[k];
  }
  std::vector<int> sample_tri;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (keep[i]) {
      axis.samples.push_back(raw[i]);
      sample_tri.push_back(raw_tri[i]);
    } else {
      ++axis.buried_samples;
    }
  }
  if (axis.samples.size() < 8) Fail(what, ": only ", axis.samples.size(), " surface samples are not buried");
  std::vector<std::pair<K::Point_3, int>> points;
  points.reserve(axis.samples.size());
  for (size_t i = 0; i < axis.samples.size(); ++i) {
    const Vec3& p = axis.samples[i];
    points.emplace_back(K::Point_3(p.x(), p.y(), p.z()), static_cast<int>(i));
  }
  Delaunay dt(points.begin(), points.end());
  std::vector<Cell> cells;
  cells.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    Cell cell;
    for (int k = 0; k < 4; ++k) cell.ids[k] = c->vertex(k)->info();
    std::sort(cell.ids.begin(), cell.ids.end());
    cells.push_back(cell);
  }
  // The triangulation of points in general position is unique; sorting the cells by their sample
  // indices makes the output order independent of CGAL's internal storage order.
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) { return a.ids < b.ids; });
  axis.delaunay_cells = static_cast<int>(cells.size());

  const double min_radius = opts.min_radius_factor * axis.sample_spacing;
  Eigen::AlignedBox3d box = axis.bounds;
  std::vector<MedialSphere> sphere(cells.size());
  std::vector<char> ok(cells.size(), 0);
  std::atomic<int> winding_queries{0};
  tbb::parallel_for(size_t{0}, cells.size(), [&](size_t i) {
    const auto& ids = cells[i].ids;
    const Vec3& a = axis.samples[ids[0]];
    const Vec3 b = axis.samples[ids[1]] - a, c = axis.samples[ids[2]] - a, d = axis.samples[ids[3]] - a;
    // Circumcentre of the tetrahedron (a, a+b, a+c, a+d): solves 2 [b c d]^T x = (|b|^2, |c|^2, |d|^2).
    Mat3 M;
    M.row(0) = 2.0 * b;
    M.row(1) = 2.0 * c;
    M.row(2) = 2.0 * d;
    const double det = M.determinant();
    if (!(std::abs(det) > 1e-30)) return;
    const Vec3 x = M.partialPivLu().solve(Vec3(b.squaredNorm(), c.squaredNorm(), d.squaredNorm()));
    const Vec3 centre = a + x;
    if (!centre.allFinite() || !box.contains(centre)) return;
    const double radius = x.norm();
    if (radius < min_radius) return;
    // Inside test. Fast path: the sphere touches the surface at its four samples, so the sign of
    // (centre - p_k) . n_k (n_k: the sampled triangle's outward normal) says on which side of the
    // surface the sphere lies there. When all four agree clearly, that is the answer; otherwise (open
    // rims, sheets, flipped faces, undersampling) the generalized winding number decides.
    const bool small = radius < kSmallRadiusFactor * axis.sample_spacing;
    const double margin = small ? kSmallSphereCos : kVoteMargin;
    int votes_in = 0, votes_out = 0;
    for (int k = 0; k < 4; ++k) {
      const double s_k = (centre - axis.samples[ids[k]]).dot(unit_normal[sample_tri[ids[k]]]) / radius;
      votes_in += s_k < -margin;
      votes_out += s_k > margin;
    }
    if (votes_out == 4) return;
    bool closed_parts = true;
    for (int k = 0; k < 4; ++k) closed_parts = closed_parts && part_closed[part[sample_tri[ids[k]]]];
    if (votes_in != 4 || !closed_parts) {
      if (small) return;
      ++winding_queries;
    }
    if (votes_in != 4 && winding.Evaluate(centre) < opts.inside_threshold) return;
    double max_angle = 0.0;
    std::array<Vec3, 4> u;
    for (int k = 0; k < 4; ++k) u[k] = (axis.samples[ids[k]] - centre).normalized();
    for (int p = 0; p < 4; ++p) {
      for (int q = p + 1; q < 4; ++q) max_angle = std::max(max_angle, std::acos(std::clamp(u[p].dot(u[q]), -1.0, 1.0)));
    }
    sphere[i] = MedialSphere{centre, radius, max_angle};
    ok[i] = 1;
  });
  for (size_t i = 0; i < cells.size(); ++i) {
    if (ok[i]) axis.spheres.push_back(sphere[i]);
  }
  axis.winding_queries = winding_queries.load();
  std::vector<Vec3> centres(axis.spheres.size());
  for (size_t i = 0; i < centres.size(); ++i) centres[i] = axis.spheres[i].p_OS;
  const double cell = opts.grid_cell > 0 ? opts.grid_cell : 4.0 * axis.sample_spacing;
  axis.grid = SphereGrid(centres, cell);
  return axis;
}

}  // namespace bigrasp
