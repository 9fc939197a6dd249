#include "varen/model/io/float_range.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "varen/model/error.h"

namespace varen::model {
namespace {

bool fits_float(double value) {
  return std::isfinite(value) && std::abs(value) <= static_cast<double>(std::numeric_limits<float>::max());
}

}  // namespace

Eigen::Index first_row_outside_float(const Eigen::MatrixX3d& values) {
  for (Eigen::Index row = 0; row < values.rows(); ++row)
    for (int c = 0; c < 3; ++c)
      if (!fits_float(values(row, c))) return row;
  return -1;
}

void check_float_coordinates(const Eigen::MatrixX3d& values, const std::string& path, const std::string& what) {
  const Eigen::Index row = first_row_outside_float(values);
  if (row < 0) return;
  double bad = 0.0;
  for (int c = 0; c < 3; ++c)
    if (!fits_float(values(row, c))) bad = values(row, c);
  char text[32];
  std::snprintf(text, sizeof(text), "%g", bad);
  throw file_error(
      path, what + " " + std::to_string(row) + " has a coordinate that is not a finite 32-bit float (" + text + ")");
}

}  // namespace varen::model
