#include "render/image.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "core/error.h"

namespace bigrasp::render {
namespace {

uint8_t ToByte(double c) {
  if (!(c > 0.0)) return 0;  // also NaN
  if (c >= 1.0) return 255;
  return static_cast<uint8_t>(std::lround(c * 255.0));
}

}  // namespace

Image::Image(int w, int h, const Vec3& fill) : width(w), height(h) {
  if (w < 0 || h < 0) Fail("create image: size ", w, " x ", h, "; expected non-negative");
  rgb.resize(3 * static_cast<size_t>(w) * static_cast<size_t>(h));
  const uint8_t c[3] = {ToByte(fill.x()), ToByte(fill.y()), ToByte(fill.z())};
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = c[0];
    rgb[i + 1] = c[1];
    rgb[i + 2] = c[2];
  }
}

void Image::Set(int x, int y, const Vec3& rgb01) {
  if (!Contains(x, y)) return;
  const size_t i = 3 * (static_cast<size_t>(y) * width + x);
  rgb[i] = ToByte(rgb01.x());
  rgb[i + 1] = ToByte(rgb01.y());
  rgb[i + 2] = ToByte(rgb01.z());
}

void Image::Blend(int x, int y, const Vec3& rgb01, double alpha) {
  if (!Contains(x, y) || !(alpha > 0.0)) return;
  alpha = std::min(alpha, 1.0);
  Set(x, y, (1.0 - alpha) * Get(x, y) + alpha * rgb01);
}

Vec3 Image::Get(int x, int y) const {
  BIGRASP_CHECK(Contains(x, y), "pixel (", x, ", ", y, ") outside ", width, " x ", height);
  const size_t i = 3 * (static_cast<size_t>(y) * width + x);
  return Vec3(rgb[i], rgb[i + 1], rgb[i + 2]) / 255.0;
}

void Image::Paste(const Image& src, int x, int y) {
  for (int sy = 0; sy < src.height; ++sy) {
    const int ty = y + sy;
    if (ty < 0 || ty >= height) continue;
    for (int sx = 0; sx < src.width; ++sx) {
      const int tx = x + sx;
      if (tx < 0 || tx >= width) continue;
      std::memcpy(&rgb[3 * (static_cast<size_t>(ty) * width + tx)],
                  &src.rgb[3 * (static_cast<size_t>(sy) * src.width + sx)], 3);
    }
  }
}

void WritePng(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0) {
    Fail("write png '", path, "': empty image (", image.width, " x ", image.height, ")");
  }
  BIGRASP_CHECK(image.rgb.size() == 3 * static_cast<size_t>(image.width) * image.height, "image buffer size");
  // Open the file ourselves so the message can carry errno's reason.
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) Fail("write png '", path, "': cannot open for writing: ", std::strerror(errno));
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const int ok = png_image_write_to_stdio(&png, file, 0, image.rgb.data(), 0, nullptr);
  const std::string message = png.message;
  png_image_free(&png);
  const bool closed = std::fclose(file) == 0;
  if (!ok) Fail("write png '", path, "': ", message);
  if (!closed) Fail("write png '", path, "': cannot close: ", std::strerror(errno));
}

Image ReadPng(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    const std::string message = png.message;
    png_image_free(&png);
    Fail("read png '", path, "': ", message);
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  png_color white{255, 255, 255};
  if (!png_image_finish_read(&png, &white, image.rgb.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    Fail("read png '", path, "': ", message);
  }
  png_image_free(&png);
  return image;
}

}  // namespace bigrasp::render
