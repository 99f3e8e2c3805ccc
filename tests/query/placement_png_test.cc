// query --base-placement --png (tools/placement_png.cc, the CLI layer): the heat map of a synthetic
// placement result, read back: its size follows the grid, the object and the best placement are
// marked where their x, y are, the colour scale runs with the counts; an unwritable path is an Error.
#include "tools/placement_png.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/error.h"
#include "render/image.h"

namespace bigrasp::tools {
namespace {

namespace fs = std::filesystem;

query::PlacementResult Synthetic() {
  query::PlacementResult r;
  r.nx = 21;
  r.ny = 11;
  r.step = 0.1;
  r.x0 = -1.0;
  r.y0 = -0.5;
  r.best_count.assign(r.nx * r.ny, 0);
  for (int iy = 0; iy < r.ny; ++iy)
    for (int ix = 0; ix < r.nx; ++ix) r.best_count[ix + r.nx * iy] = ix;  // grows along x
  r.p_WO = Vec3(0.0, 0.0, 0.8);
  query::Placement best;
  best.x = 0.7;
  best.y = 0.3;
  best.reachable_grasps = 17;
  r.ranked.push_back(best);
  return r;
}

TEST(PlacementPng, HeatMapMarksTheObjectAndTheBestPlacement) {
  const fs::path dir = fs::path(BIGRASP_BINARY_DIR) / "test_scratch" / "placement_png";
  fs::create_directories(dir);
  const std::string png = (dir / "placement.png").string();
  fs::remove(png);
  const query::PlacementResult r = Synthetic();
  WritePlacementPng(r, png);
  const render::Image img = render::ReadPng(png);
  // scale = max(2, 480 / nx) pixels per cell; margins 40, colour bar 120, title 20.
  const int scale = 480 / r.nx;
  EXPECT_EQ(img.width, r.nx * scale + 2 * 40 + 120);
  EXPECT_EQ(img.height, r.ny * scale + 2 * 40 + 20);
  auto pixel = [&](double x, double y) {
    return Eigen::Vector2i(static_cast<int>(40 + ((x - r.x0) / r.step + 0.5) * scale),
                           static_cast<int>(60 + (r.ny - 0.5 - (y - r.y0) / r.step) * scale));
  };
  // The object: a filled red disc at p_WO's x, y.
  const Eigen::Vector2i o = pixel(r.p_WO.x(), r.p_WO.y());
  const Vec3 red = img.Get(o.x(), o.y());
  EXPECT_GT(red.x(), 0.9);
  EXPECT_LT(red.y(), 0.3);
  // The best placement: a white ring around its x, y (radius 2 * scale), its centre not white.
  const Eigen::Vector2i b = pixel(r.ranked.front().x, r.ranked.front().y);
  const Vec3 ring = img.Get(b.x(), b.y() + 2 * scale);
  EXPECT_GT(ring.minCoeff(), 0.9) << ring.transpose();
  // Counts grow along x: viridis runs dark (purple) to bright (yellow).
  const Vec3 low = img.Get(pixel(r.x0, -0.4).x(), pixel(r.x0, -0.4).y());
  const Vec3 high = img.Get(pixel(r.x0 + (r.nx - 1) * r.step, -0.4).x(), pixel(r.x0, -0.4).y());
  EXPECT_LT(low.sum(), high.sum());
}

TEST(PlacementPng, UnwritablePathIsAnError) {
  try {
    WritePlacementPng(Synthetic(), "/nonexistent/dir/placement.png");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("write png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bigrasp::tools
