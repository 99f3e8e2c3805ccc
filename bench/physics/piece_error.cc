// piece_error MESH[:SCALE] ...: the convex pieces of each mesh (physics/convex_pieces.h, default
// options, after the default load-time repair) and their surface error, one markdown table row per
// mesh: triangles, pieces, dropped thin pieces, time, then the error beyond the object (mean / p95 /
// max, mm) and missing from it (mean / p95 / max, mm), from samples every 2 mm.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "physics/convex_pieces.h"

int main(int argc, char** argv) {
  using namespace bigrasp;
  std::printf("| mesh | triangles | pieces | thin dropped | time s | beyond mean / p95 / max mm | missing mean / p95 / max mm |\n");
  std::printf("|---|---:|---:|---:|---:|---|---|\n");
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    MeshLoadOptions lo;
    const size_t colon = arg.rfind(':');
    if (colon != std::string::npos && colon > 1) {
      lo.scale = std::stod(arg.substr(colon + 1));
      arg = arg.substr(0, colon);
    }
    try {
      const TriangleMesh mesh = LoadRepairedMesh(arg, lo, MeshRepairOptions{});
      const ConvexPieces p = ComputeConvexPieces(mesh, ConvexPieceOptions{});
      if (std::getenv("BIGRASP_DEBUG_PIECES")) {
        for (const auto& h : p.hulls_O) {
          Eigen::AlignedBox3d bb;
          for (const Vec3& v : h) bb.extend(v);
          std::fprintf(stderr, "piece: %zu vertices, box %g %g %g .. %g %g %g\n", h.size(), bb.min().x(), bb.min().y(), bb.min().z(), bb.max().x(), bb.max().y(), bb.max().z());
        }
      }
      const PieceSurfaceError e = MeasurePieceSurfaceError(mesh, p, 0.002);
      const std::string name = arg.substr(arg.rfind('/') + 1);
      std::printf("| %s | %zu | %zu | %d | %.2f | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f |\n", name.c_str(),
                  mesh.NumTriangles(), p.hulls_O.size(), p.dropped_thin, p.seconds, 1e3 * e.beyond_mean,
                  1e3 * e.beyond_p95, 1e3 * e.beyond_max, 1e3 * e.missing_mean, 1e3 * e.missing_p95,
                  1e3 * e.missing_max);
    } catch (const Error& e) {
      std::printf("| %s | error: %s |\n", arg.c_str(), e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
