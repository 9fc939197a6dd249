#include "varen/tools/webview/typed_arrays.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

// Appends the little-endian bytes of `value`.
template <typename T>
void append(std::string& out, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  std::uint32_t probe = 1;
  const bool little_endian = *reinterpret_cast<unsigned char*>(&probe) == 1;
  if (!little_endian) std::reverse(bytes, bytes + sizeof(T));
  out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

}  // namespace

std::string float32_bytes(const Eigen::MatrixX3d& points, double scale) {
  std::string out;
  out.reserve(static_cast<size_t>(points.rows()) * 12);
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    for (int c = 0; c < 3; ++c) append(out, static_cast<float>(scale * points(i, c)));
  return out;
}

std::string index_bytes(const Eigen::MatrixX3i& faces, bool* wide) {
  if (faces.size() > 0 && faces.minCoeff() < 0) throw Error("triangle index is negative");
  *wide = faces.size() > 0 && faces.maxCoeff() > 65535;
  std::string out;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      if (*wide) {
        append(out, static_cast<std::uint32_t>(faces(f, c)));
      } else {
        append(out, static_cast<std::uint16_t>(faces(f, c)));
      }
    }
  }
  return out;
}

std::string rgb8_bytes(const Eigen::MatrixX3d& colors) {
  std::string out;
  out.reserve(static_cast<size_t>(colors.size()));
  for (Eigen::Index i = 0; i < colors.rows(); ++i)
    for (int c = 0; c < 3; ++c)
      out += static_cast<char>(static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(colors(i, c), 0.0, 1.0))));
  return out;
}

}  // namespace varen::tools
