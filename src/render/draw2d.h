// 2D drawing and compositing on Images: shapes, a built-in 5x7 bitmap font, colour bars, heat maps
// and tiling several views. Coordinates are pixels, x right, y down, (0, 0) the top-left pixel's
// top-left corner (pixel (i, j) covers [i, i+1) x [j, j+1)). Everything is clipped to the image.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "render/colormap.h"
#include "render/image.h"

namespace bigrasp::render {

/// Lays images out in a grid of `columns` (>= 1) columns, left to right then top to bottom. Each
/// cell is as large as the largest image; smaller images are centred. `gap` pixels of background
/// separate cells and surround the grid. An empty list gives an empty Image.
Image Tile(const std::vector<Image>& images, int columns, int gap = 0,
           const Vec3& background = Vec3(1, 1, 1));

/// Filled axis-aligned rectangle with top-left pixel (x, y), w x h pixels.
void FillRect(Image* image, int x, int y, int w, int h, const Vec3& rgb);
/// Rectangle outline, `thickness` pixels wide, inside the w x h rectangle.
void DrawRect(Image* image, int x, int y, int w, int h, const Vec3& rgb, int thickness = 1);
/// Antialiased line segment of width `thickness` (pixels) between points (x0, y0) and (x1, y1) with
/// round caps.
void DrawLine(Image* image, double x0, double y0, double x1, double y1, const Vec3& rgb,
              double thickness = 1.0);
/// Antialiased circle of `radius` pixels centred at (cx, cy): filled, or an outline of width
/// `thickness`.
void DrawCircle(Image* image, double cx, double cy, double radius, const Vec3& rgb, bool filled = true,
                double thickness = 1.0);

/// Draws `text` with the built-in 5x7 font (ASCII 32..126; other bytes draw as '?'; the
/// descenders of g j p q y use an 8th row), each font pixel a scale x scale block, top-left of the
/// first glyph at (x, y). Glyphs advance 6 * scale pixels; '\n' starts a new line 9 * scale lower.
void DrawText(Image* image, int x, int y, const std::string& text, const Vec3& rgb, int scale = 2);
/// Size in pixels of the box DrawText may ink for `text`: (6 * longest line - 1) * scale wide,
/// (9 * (lines - 1) + 8) * scale high (0 for empty text).
int TextWidth(const std::string& text, int scale = 2);
int TextHeight(const std::string& text, int scale = 2);

/// A colour bar in the w x h rectangle at (x, y): vertical (min at the bottom) when h >= w, else
/// horizontal (min at the left), with a thin dark border, min / mid / max tick labels (3 significant
/// digits) beside it and `label` above it. Labels may extend outside the rectangle (right of a
/// vertical bar, below a horizontal one); leave about 60 pixels (scale 2).
void DrawColorBar(Image* image, int x, int y, int w, int h, const ColorMap& colormap, double min,
                  double max, const std::string& label, int text_scale = 2);

/// A heat map of an nx x ny grid: values[ix + nx * iy], drawn with iy = 0 at the BOTTOM (y up, as a
/// map of the plane) and each cell a pixel_scale x pixel_scale block. Values are mapped by
/// Normalize(v, vmin, vmax); non-finite values (NaN: no data) get `nan_rgb`. If vmin >= vmax the
/// range is taken from the finite values. Throws Error if values.size() != nx * ny or a size is < 1.
Image HeatMap(const std::vector<double>& values, int nx, int ny, const ColorMap& colormap,
              double vmin = 0.0, double vmax = 0.0, int pixel_scale = 4,
              const Vec3& nan_rgb = Vec3(0.85, 0.85, 0.85));

}  // namespace bigrasp::render
