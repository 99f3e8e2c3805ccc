// Harness: time load + medial axis + grasp candidates per mesh (median of --repeat runs).
// Usage: build/bench/bench_objects [--repeat N] [--samples N] [mesh[:scale] ...]
// Without meshes: the bundled vase and bicycle and three shared test meshes (docs/bench/objects.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"

using namespace bigrasp;

namespace {
double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  MedialOptions mopts;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else if (a == "--samples" && i + 1 < argc) {
      mopts.num_samples = std::atoi(argv[++i]);
    } else if (a == "--min-radius-factor" && i + 1 < argc) {
      mopts.min_radius_factor = std::atof(argv[++i]);
    } else {
      meshes.push_back(a);
    }
  }
  if (meshes.empty()) {
    const std::string src = BIGRASP_SOURCE_DIR, shared = BIGRASP_SHARED_DATA;
    meshes = {src + "/data/objects/vase.obj", src + "/data/objects/bicycle.obj", shared + "/objects/vase_aws.dae",
              shared + "/objects/bicycle_pybullet.stl:0.62", shared + "/objects/ycb_003_cracker_box.obj"};
  }
  std::printf("| mesh | triangles | spheres | candidates (axis/rim) | load s | repair s | medial s | candidates s | total s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  int under_1s = 0;
  for (const auto& spec : meshes) {
    std::string path = spec;
    MeshLoadOptions lopts;
    const auto colon = spec.rfind(':');
    if (colon != std::string::npos && colon > 1) {
      path = spec.substr(0, colon);
      lopts.scale = std::atof(spec.c_str() + colon + 1);
    }
    std::vector<double> tl, tr, tm, tc, tt;
    size_t tris = 0, spheres = 0;
    CandidateStats st;
    for (int r = 0; r < repeat; ++r) {
      const double t0 = Now();
      TriangleMesh mesh = LoadMesh(path, lopts);
      const double t0r = Now();
      RepairObjectMesh(&mesh);  // as PrepareObject does (geometry/mesh_repair.h)
      const double t1 = Now();
      const MedialAxis axis = ComputeMedialAxis(mesh, mopts, 1);
      const double t2 = Now();
      const auto cands = ComputeCandidates(axis, CandidateOptions{}, &st);
      const double t3 = Now();
      tl.push_back(t0r - t0);
      tr.push_back(t1 - t0r);
      tm.push_back(t2 - t1);
      tc.push_back(t3 - t2);
      tt.push_back(t3 - t0);
      tris = mesh.NumTriangles();
      spheres = axis.spheres.size();
    }
    auto med = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const std::string name = spec.substr(spec.find_last_of('/') + 1);
    std::printf("| %s | %zu | %zu | %d (%d/%d) | %.3f | %.3f | %.3f | %.3f | %.3f |\n", name.c_str(), tris, spheres,
                st.axis_candidates + st.rim_candidates, st.axis_candidates, st.rim_candidates, med(tl), med(tr), med(tm),
                med(tc), med(tt));
    std::fflush(stdout);
    if (med(tt) < 1.0) ++under_1s;
  }
  std::printf("\nTarget (issue 3) \"under 1 s per mesh\" (median total): met for %d of %zu meshes.\n", under_1s,
              meshes.size());
  return 0;
}
