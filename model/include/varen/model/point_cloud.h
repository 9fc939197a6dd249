#pragma once
// The point set every cleaning and registration step works on.

#include <Eigen/Core>
#include <string>

namespace varen::model {

// N points in metres, in the scanner's (or model's) frame. Optional per-point arrays are either
// empty or have exactly N rows.
struct PointCloud {
  Eigen::MatrixX3d points;                                 // N x 3 positions (metres).
  Eigen::MatrixX3d normals;                                // N x 3 unit normals, or 0 rows.
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> colors;  // N x 3 RGB, or 0 rows.

  Eigen::Index size() const { return points.rows(); }
  bool empty() const { return points.rows() == 0; }
  bool has_normals() const { return normals.rows() == points.rows() && points.rows() > 0; }
  bool has_colors() const { return colors.rows() == points.rows() && points.rows() > 0; }
};

// Throws varen::Error naming `source` when a coordinate or normal is NaN or infinite, or when an
// optional array's row count differs from the point count.
void validate_point_cloud(const PointCloud& cloud, const std::string& source);

}  // namespace varen::model
