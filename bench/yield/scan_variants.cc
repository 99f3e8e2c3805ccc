// The damaged copies of a scan for the yield page's scan library (bench/yield/scans.sh, issue 27):
// what scan libraries ship. Writes into OUTDIR, never into the repository:
//   NAME_inward.obj          every part wound inward (multi-part meshes: the odd parts only, so the
//                            windings are mixed per part)
//   NAME_punched.obj         HOLES holes punched: a seed triangle and its edge neighbours removed
//                            (4 faces each), seeds drawn with core/rng.h from SEED
//   NAME_punched_inward.obj  both
//   NAME_rewritten.obj       the mesh as loaded, rewritten by the same writer: the twin the inward
//                            copy is compared with bit for bit (assimp's OBJ number parser is not
//                            exactly rounded, so a shipped OBJ and its rewrite can differ by one
//                            float ulp in a few vertices)
// Usage: scan_variants MESH OUTDIR NAME [HOLES (6)] [SEED (1)]. Prints one line per file:
// "<path> <triangles> <parts reversed> <faces removed>".
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/mesh_analysis.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"

namespace {

using bigrasp::TriangleMesh;

TriangleMesh Punch(const TriangleMesh& m, int holes, uint64_t seed, int* removed) {
  std::map<std::pair<int, int>, std::vector<int>> edge;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[i][k], b = m.triangles[i][(k + 1) % 3];
      edge[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(i));
    }
  }
  bigrasp::Rng rng(seed);
  std::set<int> gone;
  for (int h = 0; h < holes; ++h) {
    const int t = static_cast<int>(rng.Uniform() * static_cast<double>(m.triangles.size()));
    gone.insert(t);
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      for (int o : edge[{std::min(a, b), std::max(a, b)}]) gone.insert(o);
    }
  }
  TriangleMesh out = m;
  out.triangles.clear();
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    if (!gone.count(static_cast<int>(i))) out.triangles.push_back(m.triangles[i]);
  }
  *removed = static_cast<int>(gone.size());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: scan_variants MESH OUTDIR NAME [HOLES] [SEED]\n");
    return 2;
  }
  try {
    const std::string dir = argv[2], name = argv[3];
    const int holes = argc > 4 ? std::atoi(argv[4]) : 6;
    const uint64_t seed = argc > 5 ? std::strtoull(argv[5], nullptr, 10) : 1;
    const TriangleMesh m = bigrasp::LoadMesh(argv[1]);
    int parts = 0;
    bigrasp::TrianglePartIds(m, &parts);
    std::vector<int> odd;
    for (int p = 1; p < parts; p += 2) odd.push_back(p);
    const std::vector<int> reversed = parts > 1 ? odd : std::vector<int>{};
    const int n_rev = parts > 1 ? static_cast<int>(odd.size()) : 1;
    int removed = 0;
    const TriangleMesh punched = Punch(m, holes, seed, &removed);
    const struct {
      std::string suffix;
      TriangleMesh mesh;
      int rev, gone;
    } out[] = {{"_rewritten", m, 0, 0},
               {"_inward", bigrasp::ReverseWinding(m, reversed), n_rev, 0},
               {"_punched", punched, 0, removed},
               {"_punched_inward", bigrasp::ReverseWinding(punched, reversed), n_rev, removed}};
    for (const auto& o : out) {
      const std::string path = dir + "/" + name + o.suffix + ".obj";
      bigrasp::WriteObj(o.mesh, path);
      std::printf("%s %zu %d %d\n", path.c_str(), o.mesh.triangles.size(), o.rev, o.gone);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scan_variants: %s\n", e.what());
    return 1;
  }
  return 0;
}
