#include "geometry/mesh_repair.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <map>
#include <tuple>
#include <utility>

#include "core/strings.h"
#include "geometry/mesh_analysis.h"

namespace bigrasp {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// A patch whose |signed volume| is below this fraction of area^(3/2) is flat: no inside.
constexpr double kFlatVolumeFraction = 1e-6;

struct HalfEdge {
  int lo, hi;   // vertex indices, lo < hi
  int tri;
  bool up;      // the triangle traverses lo -> hi
};

std::vector<HalfEdge> SortedHalfEdges(const TriangleMesh& mesh) {
  std::vector<HalfEdge> he;
  he.reserve(3 * mesh.triangles.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      he.push_back({std::min(a, b), std::max(a, b), static_cast<int>(i), a < b});
    }
  }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.tri) < std::tie(y.lo, y.hi, y.tri);
  });
  return he;
}

void Reverse(Eigen::Vector3i* t) { std::swap((*t)[1], (*t)[2]); }

struct WalkResult {
  std::vector<int> patch;  // patch id per triangle, numbered by lowest triangle index
  int patches = 0;
  int reversed = 0;        // triangles reversed to agree with their patch's first triangle
  int conflicts = 0;
};

// Makes windings consistent across manifold edges, patch by patch, starting from each patch's
// lowest-index triangle (kept as it is).
WalkResult MakeConsistent(TriangleMesh* mesh) {
  const size_t n = mesh->triangles.size();
  const std::vector<HalfEdge> he = SortedHalfEdges(*mesh);
  // Neighbours through manifold edges: (other triangle, same direction in the input).
  std::vector<std::vector<std::pair<int, bool>>> nb(n);
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].lo == he[i].lo && he[j].hi == he[i].hi) ++j;
    if (j - i == 2 && he[i].tri != he[i + 1].tri) {
      const bool same = he[i].up == he[i + 1].up;
      nb[he[i].tri].push_back({he[i + 1].tri, same});
      nb[he[i + 1].tri].push_back({he[i].tri, same});
    }
    i = j;
  }
  WalkResult w;
  w.patch.assign(n, -1);
  std::vector<char> flip(n, 0);
  std::deque<int> queue;
  for (size_t s = 0; s < n; ++s) {
    if (w.patch[s] >= 0) continue;
    const int id = w.patches++;
    w.patch[s] = id;
    queue.push_back(static_cast<int>(s));
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop_front();
      for (const auto& [o, same] : nb[t]) {
        const char want = static_cast<char>(flip[t] ^ (same ? 1 : 0));
        if (w.patch[o] < 0) {
          w.patch[o] = id;
          flip[o] = want;
          queue.push_back(o);
        } else if (flip[o] != want) {
          ++w.conflicts;  // counted from both sides
        }
      }
    }
  }
  w.conflicts /= 2;
  for (size_t i = 0; i < n; ++i) {
    if (flip[i]) {
      Reverse(&mesh->triangles[i]);
      ++w.reversed;
    }
  }
  return w;
}

// Vertices numbered by their first use in triangle-corner order (t0.a, t0.b, t0.c, t1.a, ...);
// vertices no triangle uses keep their order after them.
void RenumberVertices(TriangleMesh* mesh) {
  std::vector<int> map(mesh->vertices.size(), -1);
  std::vector<Vec3> out;
  out.reserve(mesh->vertices.size());
  for (auto& t : mesh->triangles) {
    for (int k = 0; k < 3; ++k) {
      int& m = map[t[k]];
      if (m < 0) {
        m = static_cast<int>(out.size());
        out.push_back(mesh->vertices[t[k]]);
      }
      t[k] = m;
    }
  }
  for (size_t v = 0; v < map.size(); ++v) {
    if (map[v] < 0) out.push_back(mesh->vertices[v]);
  }
  mesh->vertices = std::move(out);
}

double TriangleArea(const TriangleMesh& m, size_t i) { return 0.5 * m.FaceNormalScaled(i).norm(); }

// Turns every patch outward by the sign of its signed volume about its area centroid.
void TurnOutward(TriangleMesh* mesh, const WalkResult& w, MeshRepairReport* r) {
  const size_t n = mesh->triangles.size();
  std::vector<double> area(w.patches, 0.0), volume(w.patches, 0.0);
  std::vector<Vec3> centroid(w.patches, Vec3::Zero());
  for (size_t i = 0; i < n; ++i) {
    const double a = TriangleArea(*mesh, i);
    area[w.patch[i]] += a;
    centroid[w.patch[i]] += a * (mesh->Corner(i, 0) + mesh->Corner(i, 1) + mesh->Corner(i, 2)) / 3.0;
  }
  for (int p = 0; p < w.patches; ++p) {
    if (area[p] > 0) centroid[p] /= area[p];
  }
  for (size_t i = 0; i < n; ++i) {
    const Vec3& c = centroid[w.patch[i]];
    const Vec3 a = mesh->Corner(i, 0) - c, b = mesh->Corner(i, 1) - c, d = mesh->Corner(i, 2) - c;
    volume[w.patch[i]] += a.dot(b.cross(d)) / 6.0;
  }
  // A flat patch's first triangle (lowest index) with a normal, for the canonical winding below.
  std::vector<Vec3> first_normal(w.patches, Vec3::Zero());
  for (size_t i = n; i-- > 0;) {
    const Vec3 nrm = mesh->FaceNormalScaled(i);
    if (nrm.squaredNorm() > 0) first_normal[w.patch[i]] = nrm;
  }
  std::vector<char> turn(w.patches, 0);
  for (int p = 0; p < w.patches; ++p) {
    if (!(std::abs(volume[p]) > kFlatVolumeFraction * std::pow(area[p], 1.5))) {
      // No inside: a canonical winding, the same whichever way the input wound it (its first
      // triangle's normal has a positive first non-zero coordinate).
      ++r->undecided_patches;
      const Vec3& f = first_normal[p];
      const double lead = f.x() != 0 ? f.x() : f.y() != 0 ? f.y() : f.z();
      turn[p] = lead < 0;
    } else if (volume[p] < 0) {
      turn[p] = 1;
      ++r->patches_turned_outward;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (turn[w.patch[i]]) Reverse(&mesh->triangles[i]);
  }
}

struct FillTriangle {
  int a, b, c;
  FillTriangle(int a_, int b_, int c_) : a(a_), b(b_), c(c_) {}
};

// Finds the loops of open edges and fills those within the limits (see the header).
void FillHoles(TriangleMesh* mesh, const MeshRepairOptions& opt, MeshRepairReport* r) {
  const std::vector<HalfEdge> he = SortedHalfEdges(*mesh);
  // Open edges, undirected, with the triangle that uses each.
  std::map<int, std::vector<int>> adj;            // vertex -> boundary neighbours
  std::map<std::pair<int, int>, int> edge_tri;    // (lo, hi) -> triangle
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].lo == he[i].lo && he[j].hi == he[i].hi) ++j;
    if (j - i == 1) {
      adj[he[i].lo].push_back(he[i].hi);
      adj[he[i].hi].push_back(he[i].lo);
      edge_tri[{he[i].lo, he[i].hi}] = he[i].tri;
    }
    i = j;
  }
  for (auto& [v, list] : adj) std::sort(list.begin(), list.end());
  const double max_area = opt.max_hole_area_fraction * r->mesh_area;
  std::map<std::pair<int, int>, char> used;
  auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  std::vector<Eigen::Vector3i> added;
  // Ascending vertices: the first vertex met of a loop is its smallest; the walk goes toward its
  // smaller neighbour first. Loops are then the same whatever the windings were.
  for (const auto& [s, s_list] : adj) {
    for (int first : s_list) {
      if (used[key(s, first)]) continue;
      std::vector<int> loop = {s};
      bool simple = s_list.size() == 2;
      int prev = s, cur = first;
      used[key(s, first)] = 1;
      while (cur != s) {
        const std::vector<int>& l = adj[cur];
        if (l.size() != 2) simple = false;
        int next = -1;
        for (int c : l) {
          if (c != prev && !used[key(cur, c)]) {
            next = c;
            break;
          }
        }
        if (next < 0 && !used[key(cur, s)] && std::find(l.begin(), l.end(), s) != l.end()) next = s;
        if (next < 0) {  // dead end: not a closed loop
          simple = false;
          break;
        }
        loop.push_back(cur);
        used[key(cur, next)] = 1;
        prev = cur;
        cur = next;
      }
      ++r->holes;
      // The loop's vector area: a lower bound of any patch spanning it.
      Vec3 vec_area = Vec3::Zero();
      for (size_t k = 0; k < loop.size(); ++k) {
        vec_area += 0.5 * mesh->vertices[loop[k]].cross(mesh->vertices[loop[(k + 1) % loop.size()]]);
      }
      double hole_area = vec_area.norm();
      bool filled = false;
      if (simple && cur == s && loop.size() >= 3 && static_cast<int>(loop.size()) <= opt.max_hole_edges &&
          hole_area <= max_area) {
        std::vector<K::Point_3> pts, third;
        for (size_t k = 0; k < loop.size(); ++k) {
          const Vec3& p = mesh->vertices[loop[k]];
          pts.emplace_back(p.x(), p.y(), p.z());
          const int a = loop[k], b = loop[(k + 1) % loop.size()];
          const auto& t = mesh->triangles[edge_tri.at(key(a, b))];
          int other = t[0];
          for (int c = 0; c < 3; ++c) {
            if (t[c] != a && t[c] != b) other = t[c];
          }
          const Vec3& q = mesh->vertices[other];
          third.emplace_back(q.x(), q.y(), q.z());
        }
        std::vector<FillTriangle> patch;
        try {
          CGAL::Polygon_mesh_processing::triangulate_hole_polyline(pts, third, std::back_inserter(patch));
        } catch (const std::exception&) {  // a CGAL precondition on a degenerate loop: left open
          patch.clear();
        }
        double patch_area = 0.0;
        std::vector<Eigen::Vector3i> tris;
        for (const FillTriangle& f : patch) {
          const Eigen::Vector3i t(loop[f.a], loop[f.b], loop[f.c]);
          const Vec3& p0 = mesh->vertices[t[0]];
          patch_area += 0.5 * (mesh->vertices[t[1]] - p0).cross(mesh->vertices[t[2]] - p0).norm();
          tris.push_back(t);
        }
        if (!patch.empty()) hole_area = patch_area;
        if (!patch.empty() && max_area > 0 && patch_area <= max_area) {
          filled = true;
          ++r->holes_filled;
          r->fill_triangles += static_cast<int>(tris.size());
          r->filled_area += patch_area;
          added.insert(added.end(), tris.begin(), tris.end());
        }
      }
      if (!filled) {
        if (simple && cur == s && loop.size() >= 3) r->open_loops.push_back(loop);
        ++r->holes_open;
        r->largest_open_hole_area = std::max(r->largest_open_hole_area, hole_area);
      }
    }
  }
  mesh->triangles.insert(mesh->triangles.end(), added.begin(), added.end());
}

std::string Percent(double part, double whole) {
  return whole > 0 ? StrPrintf("%.2g %%", 100.0 * part / whole) : std::string("? %");
}

}  // namespace

MeshRepairReport RepairObjectMesh(TriangleMesh* mesh, const MeshRepairOptions& options) {
  MeshRepairReport r;
  const bool fill = options.max_hole_area_fraction > 0;
  const std::vector<Eigen::Vector3i> input = mesh->triangles;
  const std::vector<Vec3> input_vertices = mesh->vertices;
  for (size_t i = 0; i < mesh->triangles.size(); ++i) r.mesh_area += TriangleArea(*mesh, i);
  if (options.orient) {
    const WalkResult first = MakeConsistent(mesh);
    r.reversed_to_agree = first.reversed;
    TurnOutward(mesh, first, &r);
  }
  // Canonical vertex numbering (first use in triangle-corner order): the same mesh whatever order a
  // file listed its vertices in, so that the holes below are traced alike.
  // The holes are traced (and reported, and kept as rims) also when none may be filled.
  if (options.orient || fill) {
    RenumberVertices(mesh);
    FillHoles(mesh, options, &r);
  }
  if (options.orient) {
    // Again with the fill triangles (made to agree with their patch); a patch the first pass left
    // open may now be closed and decide differently.
    const WalkResult w = MakeConsistent(mesh);
    MeshRepairReport second;
    TurnOutward(mesh, w, &second);
    r.patches = w.patches;
    r.conflicting_edges = w.conflicts;
    r.patches_turned_outward += second.patches_turned_outward;
    r.undecided_patches = second.undecided_patches;
  }
  for (size_t i = 0; i < input.size(); ++i) {
    bool same = true;
    for (int k = 0; k < 3; ++k) same = same && mesh->vertices[mesh->triangles[i][k]] == input_vertices[input[i][k]];
    r.triangles_reversed += !same;
  }
  const MeshReport after = AnalyzeMesh(*mesh);
  r.open_edges_after = after.open_edges;
  r.closed_after = after.closed;
  if (after.open_edges > 0 && !options.orient && !fill) {
    r.open_reason = StrPrintf("open, not repaired (--no-mesh-repair): %d open edges", after.open_edges);
  } else if (after.open_edges > 0) {
    r.open_reason = StrPrintf("open after repair: %d open edges", after.open_edges);
    if (r.holes_open > 0) {
      r.open_reason += StrPrintf(
          " on %d hole%s left open (largest %.3g m^2 = %s of the area; the fill limit is %g %% and %d edges)",
          r.holes_open, r.holes_open == 1 ? "" : "s", r.largest_open_hole_area,
          Percent(r.largest_open_hole_area, r.mesh_area).c_str(), 100.0 * options.max_hole_area_fraction,
          options.max_hole_edges);
    }
    r.open_reason += ": a thin shell there (inside = generalized winding number >= 0.5)";
  }
  return r;
}

std::vector<std::string> MeshRepairReport::Lines() const {
  std::vector<std::string> out;
  if (triangles_reversed == 0) {
    out.push_back(StrPrintf("orientation: outward as loaded (%d patch%s, nothing reversed)", patches,
                            patches == 1 ? "" : "es"));
  } else {
    out.push_back(StrPrintf("orientation: %d triangles reversed: %d of %d patch%s turned outward, %d triangle%s "
                            "reversed to agree with their neighbours",
                            triangles_reversed, patches_turned_outward, patches, patches == 1 ? "" : "es",
                            reversed_to_agree, reversed_to_agree == 1 ? "" : "s"));
  }
  if (undecided_patches > 0 || conflicting_edges > 0) {
    out.push_back(StrPrintf("orientation: %d flat patch%s (no inside) wound canonically, %d edge%s non-orientable",
                            undecided_patches, undecided_patches == 1 ? "" : "es", conflicting_edges,
                            conflicting_edges == 1 ? "" : "s"));
  }
  if (holes == 0) {
    out.push_back("holes: none");
  } else {
    out.push_back(StrPrintf("holes: %d found, %d filled (%d triangles, %.3g m^2 = %s of the area), %d left open", holes,
                            holes_filled, fill_triangles, filled_area, Percent(filled_area, mesh_area).c_str(),
                            holes_open));
  }
  if (!open_reason.empty()) out.push_back(open_reason);
  return out;
}

TriangleMesh LoadRepairedMesh(const std::string& path, const MeshLoadOptions& load, const MeshRepairOptions& repair,
                              MeshRepairReport* report, MeshLoadStats* stats) {
  TriangleMesh mesh = LoadMesh(path, load, stats);
  const MeshRepairReport r = RepairObjectMesh(&mesh, repair);
  if (report != nullptr) *report = r;
  return mesh;
}

TriangleMesh ReverseWinding(const TriangleMesh& mesh, const std::vector<int>& parts) {
  TriangleMesh out = mesh;
  int num_parts = 0;
  const std::vector<int> part = TrianglePartIds(mesh, &num_parts);
  for (size_t i = 0; i < out.triangles.size(); ++i) {
    if (parts.empty() || std::find(parts.begin(), parts.end(), part[i]) != parts.end()) Reverse(&out.triangles[i]);
  }
  return out;
}

}  // namespace bigrasp
