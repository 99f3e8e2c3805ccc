// RGB images and PNG input/output. Pixel (0, 0) is the top-left corner; x grows to the right, y
// grows downwards. Colours passed in and out are linear RGB in [0, 1] (no gamma curve is applied;
// values are quantised to 8 bits as round(255 * clamp(c, 0, 1))).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

namespace bigrasp::render {

/// An 8-bit RGB image, rows stored top to bottom, 3 bytes per pixel (r, g, b).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // size 3 * width * height

  Image() = default;
  /// A width x height image filled with `fill` (rgb in [0, 1]). Negative sizes are an Error.
  Image(int width, int height, const Vec3& fill = Vec3(1, 1, 1));

  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  /// Sets pixel (x, y) to rgb01 (clamped to [0, 1]); pixels outside the image are ignored.
  void Set(int x, int y, const Vec3& rgb01);
  /// Blends rgb01 over pixel (x, y) with weight alpha in [0, 1]; outside pixels are ignored.
  void Blend(int x, int y, const Vec3& rgb01, double alpha);
  /// Pixel (x, y) as rgb in [0, 1]. Precondition: Contains(x, y) (checked, InternalError).
  Vec3 Get(int x, int y) const;
  /// Copies `src` with its top-left corner at (x, y); the parts outside this image are clipped.
  void Paste(const Image& src, int x, int y);
};

/// Writes `image` as an 8-bit RGB PNG. Throws Error "write png '<path>': <reason>" when the file
/// cannot be written or the image is empty.
void WritePng(const Image& image, const std::string& path);
/// Reads any PNG (converted to 8-bit RGB; alpha is composited onto white). Throws Error
/// "read png '<path>': <reason>".
Image ReadPng(const std::string& path);

}  // namespace bigrasp::render
