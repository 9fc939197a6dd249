#include "varen/model/point_cloud.h"

#include "varen/model/error.h"

namespace varen::model {

void validate_point_cloud(const PointCloud& cloud, const std::string& source) {
  const Eigen::Index n = cloud.points.rows();
  for (Eigen::Index i = 0; i < n; ++i)
    if (!cloud.points.row(i).allFinite())
      throw file_error(source, "point " + std::to_string(i) + " has a NaN or infinite coordinate");
  if (cloud.normals.rows() != 0 && cloud.normals.rows() != n)
    throw file_error(source,
                     "has " + std::to_string(cloud.normals.rows()) + " normals for " + std::to_string(n) + " points");
  if (cloud.colors.rows() != 0 && cloud.colors.rows() != n)
    throw file_error(source,
                     "has " + std::to_string(cloud.colors.rows()) + " colours for " + std::to_string(n) + " points");
  if (cloud.normals.rows() == n && n > 0 && !cloud.normals.allFinite())
    throw file_error(source, "has NaN or infinite normals");
}

}  // namespace varen::model
