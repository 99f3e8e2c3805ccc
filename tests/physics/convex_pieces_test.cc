// Convex pieces of object meshes (physics/convex_pieces.h): a box is its own one piece, the bundled
// vase's pieces follow its surface within the measured bounds, the blob round-trips and a damaged
// blob is an error naming it.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "geometry/primitives.h"
#include "physics/convex_pieces.h"

namespace bigrasp {
namespace {

TEST(ConvexPieces, ABoxIsOnePieceWithoutError) {
  const TriangleMesh box = MakeBox(Vec3(0.3, 0.2, 0.1));
  const ConvexPieces p = ComputeConvexPieces(box);
  ASSERT_EQ(p.hulls_O.size(), 1u);
  EXPECT_EQ(p.hulls_O[0].size(), 8u);
  const PieceSurfaceError e = MeasurePieceSurfaceError(box, p, 0.005);
  EXPECT_LT(e.beyond_max, 1e-9);
  EXPECT_LT(e.missing_max, 1e-9);
}

TEST(ConvexPieces, BundledVasePiecesFollowItsSurface) {
  MeshLoadOptions lo;
  const TriangleMesh vase = LoadRepairedMesh(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/vase.obj", lo, {});
  const ConvexPieces p = ComputeConvexPieces(vase);
  const PieceSurfaceError e = MeasurePieceSurfaceError(vase, p, 0.004);
  // Measured: 5 pieces; beyond the surface mean 0.28 / p95 2.3 / max 7.0 mm (the filled waist),
  // missing mean 1.0 / p95 2.5 / max 4.8 mm (128-vertex hulls cut corners); the convex hull of the
  // whole vase would add up to ~50 mm at the neck.
  EXPECT_GE(p.hulls_O.size(), 3u);
  EXPECT_LT(e.beyond_p95, 0.004);
  EXPECT_LT(e.missing_p95, 0.004);
  EXPECT_LT(e.beyond_max, 0.01);
  // Deterministic.
  const ConvexPieces q = ComputeConvexPieces(vase);
  EXPECT_EQ(EncodeConvexPieces(p), EncodeConvexPieces(q));
}

TEST(ConvexPieces, BlobRoundTripsAndADamagedOneIsAnError) {
  ConvexPieces p;
  p.hulls_O = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}};
  const std::string blob = EncodeConvexPieces(p);
  const ConvexPieces q = DecodeConvexPieces(blob, "k", "test");
  ASSERT_EQ(q.hulls_O.size(), 1u);
  EXPECT_EQ(q.hulls_O[0], p.hulls_O[0]);
  try {
    DecodeConvexPieces(blob.substr(0, blob.size() - 3), "k", "pieces of 'vase'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pieces of 'vase': convex pieces blob truncated"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bigrasp
