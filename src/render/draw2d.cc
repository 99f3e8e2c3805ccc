#include "render/draw2d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"

namespace bigrasp::render {
namespace {

// Classic 5x7 LCD font, ASCII 32..126: 5 columns per glyph, bit k of a column = row k from the top;
// bit 7 (an 8th row) holds the descenders of g, j, p, q, y.
constexpr unsigned char kFont5x7[95][5] = {
    {0x00, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x5F, 0x00, 0x00}, {0x00, 0x07, 0x00, 0x07, 0x00},
    {0x14, 0x7F, 0x14, 0x7F, 0x14}, {0x24, 0x2A, 0x7F, 0x2A, 0x12}, {0x23, 0x13, 0x08, 0x64, 0x62},
    {0x36, 0x49, 0x55, 0x22, 0x50}, {0x00, 0x05, 0x03, 0x00, 0x00}, {0x00, 0x1C, 0x22, 0x41, 0x00},
    {0x00, 0x41, 0x22, 0x1C, 0x00}, {0x08, 0x2A, 0x1C, 0x2A, 0x08}, {0x08, 0x08, 0x3E, 0x08, 0x08},
    {0x00, 0x50, 0x30, 0x00, 0x00}, {0x08, 0x08, 0x08, 0x08, 0x08}, {0x00, 0x60, 0x60, 0x00, 0x00},
    {0x20, 0x10, 0x08, 0x04, 0x02}, {0x3E, 0x51, 0x49, 0x45, 0x3E}, {0x00, 0x42, 0x7F, 0x40, 0x00},
    {0x42, 0x61, 0x51, 0x49, 0x46}, {0x21, 0x41, 0x45, 0x4B, 0x31}, {0x18, 0x14, 0x12, 0x7F, 0x10},
    {0x27, 0x45, 0x45, 0x45, 0x39}, {0x3C, 0x4A, 0x49, 0x49, 0x30}, {0x01, 0x71, 0x09, 0x05, 0x03},
    {0x36, 0x49, 0x49, 0x49, 0x36}, {0x06, 0x49, 0x49, 0x29, 0x1E}, {0x00, 0x36, 0x36, 0x00, 0x00},
    {0x00, 0x56, 0x36, 0x00, 0x00}, {0x08, 0x14, 0x22, 0x41, 0x00}, {0x14, 0x14, 0x14, 0x14, 0x14},
    {0x00, 0x41, 0x22, 0x14, 0x08}, {0x02, 0x01, 0x51, 0x09, 0x06}, {0x32, 0x49, 0x79, 0x41, 0x3E},
    {0x7E, 0x11, 0x11, 0x11, 0x7E}, {0x7F, 0x49, 0x49, 0x49, 0x36}, {0x3E, 0x41, 0x41, 0x41, 0x22},
    {0x7F, 0x41, 0x41, 0x22, 0x1C}, {0x7F, 0x49, 0x49, 0x49, 0x41}, {0x7F, 0x09, 0x09, 0x09, 0x01},
    {0x3E, 0x41, 0x49, 0x49, 0x7A}, {0x7F, 0x08, 0x08, 0x08, 0x7F}, {0x00, 0x41, 0x7F, 0x41, 0x00},
    {0x20, 0x40, 0x41, 0x3F, 0x01}, {0x7F, 0x08, 0x14, 0x22, 0x41}, {0x7F, 0x40, 0x40, 0x40, 0x40},
    {0x7F, 0x02, 0x0C, 0x02, 0x7F}, {0x7F, 0x04, 0x08, 0x10, 0x7F}, {0x3E, 0x41, 0x41, 0x41, 0x3E},
    {0x7F, 0x09, 0x09, 0x09, 0x06}, {0x3E, 0x41, 0x51, 0x21, 0x5E}, {0x7F, 0x09, 0x19, 0x29, 0x46},
    {0x46, 0x49, 0x49, 0x49, 0x31}, {0x01, 0x01, 0x7F, 0x01, 0x01}, {0x3F, 0x40, 0x40, 0x40, 0x3F},
    {0x1F, 0x20, 0x40, 0x20, 0x1F}, {0x3F, 0x40, 0x38, 0x40, 0x3F}, {0x63, 0x14, 0x08, 0x14, 0x63},
    {0x07, 0x08, 0x70, 0x08, 0x07}, {0x61, 0x51, 0x49, 0x45, 0x43}, {0x00, 0x7F, 0x41, 0x41, 0x00},
    {0x02, 0x04, 0x08, 0x10, 0x20}, {0x00, 0x41, 0x41, 0x7F, 0x00}, {0x04, 0x02, 0x01, 0x02, 0x04},
    {0x40, 0x40, 0x40, 0x40, 0x40}, {0x00, 0x01, 0x02, 0x04, 0x00}, {0x20, 0x54, 0x54, 0x54, 0x78},
    {0x7F, 0x48, 0x44, 0x44, 0x38}, {0x38, 0x44, 0x44, 0x44, 0x20}, {0x38, 0x44, 0x44, 0x48, 0x7F},
    {0x38, 0x54, 0x54, 0x54, 0x18}, {0x08, 0x7E, 0x09, 0x01, 0x02}, {0x98, 0xA4, 0xA4, 0xA4, 0x7C},
    {0x7F, 0x08, 0x04, 0x04, 0x78}, {0x00, 0x44, 0x7D, 0x40, 0x00}, {0x00, 0x80, 0x84, 0x7D, 0x00},
    {0x7F, 0x10, 0x28, 0x44, 0x00}, {0x00, 0x41, 0x7F, 0x40, 0x00}, {0x7C, 0x04, 0x18, 0x04, 0x78},
    {0x7C, 0x08, 0x04, 0x04, 0x78}, {0x38, 0x44, 0x44, 0x44, 0x38}, {0xFC, 0x24, 0x24, 0x24, 0x18},
    {0x18, 0x24, 0x24, 0x24, 0xFC}, {0x7C, 0x08, 0x04, 0x04, 0x08}, {0x48, 0x54, 0x54, 0x54, 0x20},
    {0x04, 0x3F, 0x44, 0x40, 0x20}, {0x3C, 0x40, 0x40, 0x20, 0x7C}, {0x1C, 0x20, 0x40, 0x20, 0x1C},
    {0x3C, 0x40, 0x30, 0x40, 0x3C}, {0x44, 0x28, 0x10, 0x28, 0x44}, {0x1C, 0xA0, 0xA0, 0xA0, 0x7C},
    {0x44, 0x64, 0x54, 0x4C, 0x44}, {0x00, 0x08, 0x36, 0x41, 0x00}, {0x00, 0x00, 0x7F, 0x00, 0x00},
    {0x00, 0x41, 0x36, 0x08, 0x00}, {0x08, 0x04, 0x08, 0x10, 0x08}};

constexpr int kAdvance = 6;  // glyph width 5 + 1 spacing, in font pixels
constexpr int kLine = 9;     // glyph height 7 + 2 spacing

// Coverage in [0, 1] of a pixel whose centre is at signed distance d (negative inside) from an edge.
double Coverage(double d) { return std::clamp(0.5 - d, 0.0, 1.0); }

std::string FormatTick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

}  // namespace

Image Tile(const std::vector<Image>& images, int columns, int gap, const Vec3& background) {
  if (columns < 1) Fail("tile images: columns ", columns, "; expected >= 1");
  if (gap < 0) Fail("tile images: gap ", gap, "; expected >= 0");
  if (images.empty()) return Image();
  int cw = 0, ch = 0;
  for (const auto& im : images) {
    cw = std::max(cw, im.width);
    ch = std::max(ch, im.height);
  }
  const int n = static_cast<int>(images.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  Image out(cols * cw + (cols + 1) * gap, rows * ch + (rows + 1) * gap, background);
  for (int i = 0; i < n; ++i) {
    const int cx = gap + (i % cols) * (cw + gap), cy = gap + (i / cols) * (ch + gap);
    out.Paste(images[i], cx + (cw - images[i].width) / 2, cy + (ch - images[i].height) / 2);
  }
  return out;
}

void FillRect(Image* image, int x, int y, int w, int h, const Vec3& rgb) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, image->width), y1 = std::min(y + h, image->height);
  for (int j = y0; j < y1; ++j) {
    for (int i = x0; i < x1; ++i) image->Set(i, j, rgb);
  }
}

void DrawRect(Image* image, int x, int y, int w, int h, const Vec3& rgb, int thickness) {
  const int t = std::max(1, std::min({thickness, (w + 1) / 2, (h + 1) / 2}));
  FillRect(image, x, y, w, t, rgb);
  FillRect(image, x, y + h - t, w, t, rgb);
  FillRect(image, x, y, t, h, rgb);
  FillRect(image, x + w - t, y, t, h, rgb);
}

void DrawLine(Image* image, double x0, double y0, double x1, double y1, const Vec3& rgb, double thickness) {
  const double hw = 0.5 * std::max(thickness, 0.0);
  const int ix0 = static_cast<int>(std::floor(std::min(x0, x1) - hw - 1));
  const int ix1 = static_cast<int>(std::ceil(std::max(x0, x1) + hw + 1));
  const int iy0 = static_cast<int>(std::floor(std::min(y0, y1) - hw - 1));
  const int iy1 = static_cast<int>(std::ceil(std::max(y0, y1) + hw + 1));
  const Eigen::Vector2d a(x0, y0), ab(x1 - x0, y1 - y0);
  const double len2 = ab.squaredNorm();
  for (int j = std::max(iy0, 0); j <= std::min(iy1, image->height - 1); ++j) {
    for (int i = std::max(ix0, 0); i <= std::min(ix1, image->width - 1); ++i) {
      const Eigen::Vector2d p(i + 0.5, j + 0.5);
      const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d = (p - (a + t * ab)).norm() - hw;
      // Thin lines (< 1 px) keep their full darkness but fade by width (coverage stays honest).
      const double cov = thickness < 1.0 ? Coverage(d - 0.5 + hw) * thickness : Coverage(d);
      image->Blend(i, j, rgb, cov);
    }
  }
}

void DrawCircle(Image* image, double cx, double cy, double radius, const Vec3& rgb, bool filled,
                double thickness) {
  const double reach = radius + 0.5 * thickness + 1.0;
  for (int j = std::max(0, static_cast<int>(std::floor(cy - reach)));
       j <= std::min(image->height - 1, static_cast<int>(std::ceil(cy + reach))); ++j) {
    for (int i = std::max(0, static_cast<int>(std::floor(cx - reach)));
         i <= std::min(image->width - 1, static_cast<int>(std::ceil(cx + reach))); ++i) {
      const double r = std::hypot(i + 0.5 - cx, j + 0.5 - cy);
      const double d = filled ? r - radius : std::abs(r - radius) - 0.5 * thickness;
      image->Blend(i, j, rgb, Coverage(d));
    }
  }
}

void DrawText(Image* image, int x, int y, const std::string& text, const Vec3& rgb, int scale) {
  scale = std::max(scale, 1);
  int cx = x, cy = y;
  for (const char ch : text) {
    if (ch == '\n') {
      cx = x;
      cy += kLine * scale;
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(ch);
    const unsigned char* glyph = kFont5x7[(c >= 32 && c <= 126) ? c - 32 : '?' - 32];
    for (int col = 0; col < 5; ++col) {
      for (int row = 0; row < 8; ++row) {
        if (glyph[col] & (1u << row)) FillRect(image, cx + col * scale, cy + row * scale, scale, scale, rgb);
      }
    }
    cx += kAdvance * scale;
  }
}

int TextWidth(const std::string& text, int scale) {
  scale = std::max(scale, 1);
  int widest = 0, current = 0;
  for (const char ch : text) {
    if (ch == '\n') {
      current = 0;
      continue;
    }
    ++current;
    widest = std::max(widest, current);
  }
  return widest == 0 ? 0 : (widest * kAdvance - 1) * scale;
}

int TextHeight(const std::string& text, int scale) {
  if (text.empty()) return 0;
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return ((lines - 1) * kLine + 8) * std::max(scale, 1);
}

void DrawColorBar(Image* image, int x, int y, int w, int h, const ColorMap& colormap, double min, double max,
                  const std::string& label, int text_scale) {
  if (w <= 0 || h <= 0) return;
  const bool vertical = h >= w;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const double t = vertical ? (h == 1 ? 0.5 : 1.0 - (j + 0.5) / h) : (w == 1 ? 0.5 : (i + 0.5) / w);
      image->Set(x + i, y + j, colormap(t));
    }
  }
  const Vec3 ink(0.15, 0.15, 0.15);
  DrawRect(image, x - 1, y - 1, w + 2, h + 2, ink, 1);
  const int s = text_scale;
  const int th = TextHeight("0", s);
  const double ticks[3] = {min, 0.5 * (min + max), max};
  for (int k = 0; k < 3; ++k) {
    const std::string txt = FormatTick(ticks[k]);
    if (vertical) {
      const int ty = y + h - static_cast<int>(std::lround(k * 0.5 * (h - 1)));
      FillRect(image, x + w, ty - 1, 3 * s, 1, ink);
      DrawText(image, x + w + 4 * s, std::clamp(ty - th / 2, y - th / 2, y + h - th / 2), txt, ink, s);
    } else {
      const int tx = x + static_cast<int>(std::lround(k * 0.5 * (w - 1)));
      FillRect(image, tx, y + h, 1, 3 * s, ink);
      DrawText(image, tx - TextWidth(txt, s) / 2, y + h + 4 * s, txt, ink, s);
    }
  }
  if (!label.empty()) {
    const int lx = vertical ? x : x + (w - TextWidth(label, s)) / 2;
    DrawText(image, lx, y - th - 4 * s, label, ink, s);
  }
}

Image HeatMap(const std::vector<double>& values, int nx, int ny, const ColorMap& colormap, double vmin,
              double vmax, int pixel_scale, const Vec3& nan_rgb) {
  if (nx < 1 || ny < 1 || pixel_scale < 1) {
    Fail("heat map: grid ", nx, " x ", ny, ", pixel scale ", pixel_scale, "; expected all >= 1");
  }
  if (values.size() != static_cast<size_t>(nx) * ny) {
    Fail("heat map: ", values.size(), " values for a ", nx, " x ", ny, " grid; expected ",
         static_cast<size_t>(nx) * ny);
  }
  if (!(vmax > vmin)) {
    vmin = std::numeric_limits<double>::infinity();
    vmax = -vmin;
    for (double v : values) {
      if (std::isfinite(v)) {
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
    }
  }
  Image out(nx * pixel_scale, ny * pixel_scale, nan_rgb);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double v = values[ix + static_cast<size_t>(nx) * iy];
      const Vec3 c = std::isfinite(v) ? colormap(Normalize(v, vmin, vmax)) : nan_rgb;
      FillRect(&out, ix * pixel_scale, (ny - 1 - iy) * pixel_scale, pixel_scale, pixel_scale, c);
    }
  }
  return out;
}

}  // namespace bigrasp::render
