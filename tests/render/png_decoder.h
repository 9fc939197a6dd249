#pragma once
// An independent PNG decoder for tests: splits the file into chunks (checking the signature and
// every CRC with a bitwise CRC-32 of its own) and decodes 8-bit RGB non-interlaced images, what
// tools/render/png.h writes. Failures are reported as GoogleTest failures.

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "varen/tools/render/png.h"

namespace varen::testing {

using tools::RgbImage;

// Bitwise CRC-32 (ISO 3309, as PNG uses it), independent of the encoder's zlib call.
inline std::uint32_t reference_crc(const std::string& bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) ? (crc >> 1) ^ 0xedb88320u : crc >> 1;
  }
  return crc ^ 0xffffffffu;
}

inline std::uint32_t read_u32(const std::string& bytes, size_t at) {
  return (std::uint32_t(std::uint8_t(bytes[at])) << 24) | (std::uint32_t(std::uint8_t(bytes[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(bytes[at + 2])) << 8) | std::uint32_t(std::uint8_t(bytes[at + 3]));
}

struct Chunk {
  std::string type, data;
};

// Splits a PNG file into chunks, checking the signature and every CRC.
inline std::vector<Chunk> parse_chunks(const std::string& png) {
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::vector<Chunk> chunks;
  size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t length = read_u32(png, at);
    Chunk chunk{png.substr(at + 4, 4), png.substr(at + 8, length)};
    EXPECT_EQ(read_u32(png, at + 8 + length), reference_crc(chunk.type + chunk.data)) << chunk.type;
    chunks.push_back(chunk);
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size());
  return chunks;
}

inline int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

// Decodes an 8-bit RGB non-interlaced PNG (what encode_png writes).
inline RgbImage decode_png(const std::string& png) {
  const std::vector<Chunk> chunks = parse_chunks(png);
  EXPECT_GE(chunks.size(), 3u);
  EXPECT_EQ(chunks.front().type, "IHDR");
  EXPECT_EQ(chunks.back().type, "IEND");
  const std::string& header = chunks.front().data;
  RgbImage image;
  image.width = static_cast<int>(read_u32(header, 0));
  image.height = static_cast<int>(read_u32(header, 4));
  EXPECT_EQ(header.substr(8), std::string("\x08\x02\x00\x00\x00", 5));
  std::string compressed;
  for (const Chunk& chunk : chunks) {
    if (chunk.type == "IDAT") compressed += chunk.data;
  }
  const size_t stride = 3 * static_cast<size_t>(image.width);
  std::string raw((stride + 1) * image.height, '\0');
  uLongf raw_size = raw.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(&raw[0]), &raw_size, reinterpret_cast<const Bytef*>(compressed.data()),
                       compressed.size()),
            Z_OK);
  EXPECT_EQ(raw_size, raw.size());
  image.rgb.assign(stride * image.height, 0);
  for (int y = 0; y < image.height; ++y) {
    const int filter = std::uint8_t(raw[y * (stride + 1)]);
    EXPECT_LE(filter, 4);
    for (size_t i = 0; i < stride; ++i) {
      const int value = std::uint8_t(raw[y * (stride + 1) + 1 + i]);
      const int left = i >= 3 ? image.rgb[y * stride + i - 3] : 0;
      const int up = y > 0 ? image.rgb[(y - 1) * stride + i] : 0;
      const int up_left = (y > 0 && i >= 3) ? image.rgb[(y - 1) * stride + i - 3] : 0;
      const int predictor = filter == 0   ? 0
                            : filter == 1 ? left
                            : filter == 2 ? up
                            : filter == 3 ? (left + up) / 2
                                          : paeth(left, up, up_left);
      image.rgb[y * stride + i] = static_cast<std::uint8_t>(value + predictor);
    }
  }
  return image;
}

}  // namespace varen::testing
