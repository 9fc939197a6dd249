#include "varen/tools/render/png.h"

#include <zlib.h>

#include <array>
#include <cstdlib>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/file_extension.h"

namespace varen::tools {

RgbImage::RgbImage(int width_, int height_, std::uint8_t r, std::uint8_t g, std::uint8_t b)
    : width(width_), height(height_) {
  if (width_ < 0 || height_ < 0) throw Error("image size must be non-negative");
  rgb.resize(3 * static_cast<size_t>(width_) * static_cast<size_t>(height_));
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

namespace {

void append_u32(std::string& out, std::uint32_t value) {
  out.push_back(static_cast<char>((value >> 24) & 0xff));
  out.push_back(static_cast<char>((value >> 16) & 0xff));
  out.push_back(static_cast<char>((value >> 8) & 0xff));
  out.push_back(static_cast<char>(value & 0xff));
}

// A chunk is length, type, data, and the CRC-32 of type + data.
void append_chunk(std::string& out, const char type[4], const std::string& data) {
  append_u32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out += body;
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()));
  append_u32(out, static_cast<std::uint32_t>(crc));
}

std::uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
  if (pb <= pc) return static_cast<std::uint8_t>(b);
  return static_cast<std::uint8_t>(c);
}

// Filtered scanlines, each prefixed by its filter type byte (PNG specification, section 9).
std::string filter_rows(const RgbImage& image) {
  const size_t stride = 3 * static_cast<size_t>(image.width);
  const std::vector<std::uint8_t> zero_row(stride, 0);
  std::string out;
  out.reserve((stride + 1) * image.height);
  std::array<std::vector<std::uint8_t>, 5> candidates;
  for (auto& candidate : candidates) candidate.resize(stride);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* row = &image.rgb[y * stride];
    const std::uint8_t* above = y > 0 ? &image.rgb[(y - 1) * stride] : zero_row.data();
    for (size_t i = 0; i < stride; ++i) {
      const int left = i >= 3 ? row[i - 3] : 0;
      const int up = above[i];
      const int up_left = i >= 3 ? above[i - 3] : 0;
      candidates[0][i] = row[i];
      candidates[1][i] = static_cast<std::uint8_t>(row[i] - left);
      candidates[2][i] = static_cast<std::uint8_t>(row[i] - up);
      candidates[3][i] = static_cast<std::uint8_t>(row[i] - ((left + up) >> 1));
      candidates[4][i] = static_cast<std::uint8_t>(row[i] - paeth(left, up, up_left));
    }
    int best = 0;
    long best_cost = -1;
    for (int f = 0; f < 5; ++f) {
      long cost = 0;
      for (std::uint8_t byte : candidates[f]) cost += byte < 128 ? byte : 256 - byte;
      if (best_cost < 0 || cost < best_cost) {
        best_cost = cost;
        best = f;
      }
    }
    out.push_back(static_cast<char>(best));
    out.append(reinterpret_cast<const char*>(candidates[best].data()), stride);
  }
  return out;
}

}  // namespace

std::string encode_png(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0) throw Error("cannot encode an empty image as PNG");
  if (image.rgb.size() != 3 * static_cast<size_t>(image.width) * static_cast<size_t>(image.height)) {
    throw Error("image pixel buffer holds " + std::to_string(image.rgb.size()) + " bytes, expected " +
                std::to_string(3 * static_cast<size_t>(image.width) * image.height));
  }
  const std::string raw = filter_rows(image);
  uLongf compressed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string compressed(compressed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(&compressed[0]), &compressed_size, reinterpret_cast<const Bytef*>(raw.data()),
                static_cast<uLong>(raw.size()), 9) != Z_OK) {
    throw Error("zlib failed to compress the PNG image data");
  }
  compressed.resize(compressed_size);

  std::string header;
  append_u32(header, static_cast<std::uint32_t>(image.width));
  append_u32(header, static_cast<std::uint32_t>(image.height));
  header.push_back(8);  // bit depth
  header.push_back(2);  // colour type: truecolour RGB
  header.push_back(0);  // compression: deflate
  header.push_back(0);  // filter method: adaptive
  header.push_back(0);  // no interlace

  std::string png("\x89PNG\r\n\x1a\n", 8);
  append_chunk(png, "IHDR", header);
  append_chunk(png, "IDAT", compressed);
  append_chunk(png, "IEND", "");
  return png;
}

void check_png_extension(const std::string& path) {
  const std::string extension = model::lower_extension(path);
  if (extension != ".png")
    throw file_error(path, "unsupported image output extension '" + extension + "' (expected .png)");
}

void write_png(const std::string& path, const RgbImage& image) {
  check_png_extension(path);
  write_file_atomically(path, encode_png(image));
}

}  // namespace varen::tools
