#include "tools/placement_png.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/colormap.h"
#include "render/draw2d.h"
#include "render/image.h"

namespace bigrasp::tools {

void WritePlacementPng(const query::PlacementResult& r, const std::string& png_path) {
  using namespace render;
  std::vector<double> values(r.best_count.begin(), r.best_count.end());
  int vmax = 1;
  for (int v : r.best_count) vmax = std::max(vmax, v);
  const int scale = std::max(2, 480 / std::max(1, r.nx));
  const Image heat = HeatMap(values, r.nx, r.ny, ColorMapViridis, 0.0, vmax, scale);
  const int margin = 40, bar = 120;
  Image img(heat.width + 2 * margin + bar, heat.height + 2 * margin + 20);
  img.Paste(heat, margin, margin + 20);
  auto pixel = [&](double x, double y, double* px, double* py) {
    *px = margin + ((x - r.x0) / r.step + 0.5) * scale;
    *py = margin + 20 + (r.ny - 0.5 - (y - r.y0) / r.step) * scale;
  };
  double ox, oy;
  pixel(r.p_WO.x(), r.p_WO.y(), &ox, &oy);
  DrawCircle(&img, ox, oy, std::max(4, scale), Vec3(1, 0.2, 0.2), true);
  DrawText(&img, static_cast<int>(ox) + 8, static_cast<int>(oy) - 6, "object", Vec3(1, 1, 1), 1);
  if (!r.ranked.empty()) {
    double bx, by;
    pixel(r.ranked.front().x, r.ranked.front().y, &bx, &by);
    DrawCircle(&img, bx, by, std::max(6, 2 * scale), Vec3(1, 1, 1), false, 2.0);
    DrawLine(&img, bx, by, bx + 20 * std::cos(r.ranked.front().yaw), by - 20 * std::sin(r.ranked.front().yaw),
             Vec3(1, 1, 1), 2.0);
  }
  DrawText(&img, margin, 8, "reachable grasps per platform x,y (best yaw)", Vec3(0, 0, 0), 2);
  DrawColorBar(&img, heat.width + margin + 30, margin + 20, 20, heat.height, ColorMapViridis, 0, vmax,
               "grasps", 1);
  WritePng(img, png_path);
}

}  // namespace bigrasp::tools
