#pragma once
// Byte strings that a page reads straight into JavaScript typed arrays (Float32Array,
// Uint32Array, Uint16Array, Uint8Array): little-endian, tightly packed, row after row.

#include <Eigen/Core>
#include <string>

namespace varen::tools {

// N x 3 points as 3N float32, each multiplied by `scale` first (metres to the page's unit).
std::string float32_bytes(const Eigen::MatrixX3d& points, double scale = 1.0);

// F x 3 triangle indices as 3F uint16 when every index is below 65536 (`*wide` false), else
// 3F uint32 (`*wide` true), so small meshes travel in half the bytes. Throws varen::Error for a
// negative index.
std::string index_bytes(const Eigen::MatrixX3i& faces, bool* wide);

// N x 3 colours in [0, 1] as 3N uint8 (0-255, rounded, clamped).
std::string rgb8_bytes(const Eigen::MatrixX3d& colors);

}  // namespace varen::tools
