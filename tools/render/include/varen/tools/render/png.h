#pragma once
// A minimal PNG encoder for the renderer's images: 8-bit RGB, one IHDR, one IDAT (a zlib stream),
// IEND. The bytes depend only on the pixels (fixed zlib level and filter choice), so two renders of
// the same scene give byte-identical files.

#include <cstdint>
#include <string>
#include <vector>

namespace varen::tools {

// An 8-bit RGB image, rows top to bottom, pixel (x, y) at rgb[3 * (y * width + x) + c].
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  RgbImage() = default;
  // A width x height image filled with the colour (r, g, b).
  RgbImage(int width, int height, std::uint8_t r = 0, std::uint8_t g = 0, std::uint8_t b = 0);

  std::uint8_t* pixel(int x, int y) { return &rgb[3 * (static_cast<size_t>(y) * width + x)]; }
  const std::uint8_t* pixel(int x, int y) const { return &rgb[3 * (static_cast<size_t>(y) * width + x)]; }
};

// The PNG file bytes of `image`. Each row is filtered with the PNG filter (none, sub, up, average,
// Paeth) that minimises the sum of absolute filtered bytes, the usual heuristic for small files;
// the stream is deflated at zlib level 9. Throws varen::Error for an empty image or one whose
// pixel buffer does not hold width x height x 3 bytes.
std::string encode_png(const RgbImage& image);

// Throws varen::Error naming `path` unless its extension is .png (case-insensitive): lets a
// command refuse an output name before it starts drawing.
void check_png_extension(const std::string& path);

// Writes encode_png(image) to `path` atomically. Throws varen::Error naming the path on failure
// and as check_png_extension does.
void write_png(const std::string& path, const RgbImage& image);

}  // namespace varen::tools
