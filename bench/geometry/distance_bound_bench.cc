// Harness: DistanceBoundGrid build time (median of --repeat builds), memory, and LowerBound query time
// on random points near the surface (within 3 cm) and in the grown bounding box (docs/distance_bound.md).
// Usage: build/bench/bench_distance_bound [--repeat N] [--threads N] [--band B] [--cell h] [mesh[:scale] ...]
// Without meshes: the bundled vase and bicycle and two shared test meshes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/rng.h"
#include "geometry/distance_bound.h"
#include "geometry/mesh_io.h"

using namespace bigrasp;

namespace {
double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::vector<Vec3> NearPoints(const TriangleMesh& m, int n, double max_offset, uint64_t seed) {
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, i);
    const size_t t = rng.UniformInt(m.NumTriangles());
    double u = rng.Uniform(), w = rng.Uniform();
    if (u + w > 1) u = 1 - u, w = 1 - w;
    const Vec3 s = m.Corner(t, 0) + u * (m.Corner(t, 1) - m.Corner(t, 0)) + w * (m.Corner(t, 2) - m.Corner(t, 0));
    pts.push_back(s + rng.Uniform(0, max_offset) * Vec3(rng.Normal(), rng.Normal(), rng.Normal()).normalized());
  }
  return pts;
}

std::vector<Vec3> BoxPoints(const TriangleMesh& m, int n, double grow, uint64_t seed) {
  const Eigen::AlignedBox3d b = m.Bounds();
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, i);
    pts.emplace_back(rng.Uniform(b.min().x() - grow, b.max().x() + grow),
                     rng.Uniform(b.min().y() - grow, b.max().y() + grow),
                     rng.Uniform(b.min().z() - grow, b.max().z() + grow));
  }
  return pts;
}

// Finger-like sweeps: 1024 walks of 1024 steps of 1 mm in a random direction (slowly turning), each
// from a point near the surface; consecutive queries are close in space, as in hand closing.
std::vector<Vec3> WalkPoints(const TriangleMesh& m, uint64_t seed) {
  std::vector<Vec3> starts = NearPoints(m, 1024, 0.03, seed), pts;
  for (size_t w = 0; w < starts.size(); ++w) {
    Rng rng = Rng::ForStream(seed + 1, w);
    Vec3 p = starts[w], dir = Vec3(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    for (int k = 0; k < 1024; ++k) {
      pts.push_back(p);
      dir = (dir + 0.05 * Vec3(rng.Normal(), rng.Normal(), rng.Normal())).normalized();
      p += 0.001 * dir;
    }
  }
  return pts;
}

// ns per query over pts (best of 5 passes); the sum defeats dead-code elimination.
double QueryNs(const DistanceBoundGrid& g, const std::vector<Vec3>& pts, double* sum) {
  double best = 1e30;
  for (int rep = 0; rep < 5; ++rep) {
    const double t0 = Now();
    double s = 0;
    for (const Vec3& p : pts) s += g.LowerBound(p);
    best = std::min(best, (Now() - t0) / pts.size() * 1e9);
    *sum += s;
  }
  return best;
}
}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  DistanceBoundOptions opts;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else if (a == "--band" && i + 1 < argc) {
      opts.fine_band = std::atof(argv[++i]);
    } else if (a == "--cell" && i + 1 < argc) {
      opts.fine_cell = std::atof(argv[++i]);
    } else if (a == "--threads" && i + 1 < argc) {
      opts.num_threads = std::atoi(argv[++i]);
    } else {
      meshes.push_back(a);
    }
  }
  if (meshes.empty()) {
    const std::string src = BIGRASP_SOURCE_DIR, shared = BIGRASP_SHARED_DATA;
    meshes = {src + "/data/objects/vase.obj", src + "/data/objects/bicycle.obj",
              shared + "/objects/vase_aws.dae", shared + "/objects/ycb_003_cracker_box.obj",
              shared + "/objects/bicycle_pybullet.stl:0.62"};
  }
  std::printf("| mesh | triangles | size (m) | build ms (median / min) | MB | fine blocks | ns/query near (<3 cm) | "
              "ns/query box+10 cm | ns/query walks |\n|---|---|---|---|---|---|---|---|---|\n");
  double sum = 0;
  for (const std::string& spec : meshes) {
    std::string path = spec;
    MeshLoadOptions lo;
    const size_t colon = spec.rfind(':');
    if (colon != std::string::npos && colon > 1) {
      path = spec.substr(0, colon);
      lo.scale = std::atof(spec.c_str() + colon + 1);
    }
    const TriangleMesh m = LoadMesh(path, lo);
    std::vector<double> times;
    for (int r = 0; r < repeat; ++r) {
      const double t0 = Now();
      const DistanceBoundGrid g(m, opts);
      times.push_back(Now() - t0);
    }
    std::sort(times.begin(), times.end());
    const DistanceBoundGrid g(m, opts);
    const double near_ns = QueryNs(g, NearPoints(m, 1 << 20, 0.03, 1), &sum);
    const double box_ns = QueryNs(g, BoxPoints(m, 1 << 20, 0.10, 2), &sum);
    const double walk_ns = QueryNs(g, WalkPoints(m, 3), &sum);
    const Vec3 size = m.Bounds().sizes();
    const std::string name = spec.substr(spec.find_last_of('/') + 1);
    std::printf("| %s | %zu | %.2f x %.2f x %.2f | %.0f / %.0f | %.1f | %d | %.1f | %.1f | %.1f |\n", name.c_str(),
                m.NumTriangles(), size.x(), size.y(), size.z(), times[times.size() / 2] * 1e3, times[0] * 1e3,
                g.MemoryBytes() / 1048576.0, g.NumFineBlocks(), near_ns, box_ns, walk_ns);
  }
  std::fprintf(stderr, "(checksum %g)\n", sum);
  return 0;
}
