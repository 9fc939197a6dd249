#pragma once
// Conversions between the toolkit's Eigen point sets and PCL clouds (PCL stays private to
// varen_cleaning: no PCL type appears in a public header).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <vector>

namespace varen::cleaning::detail {

// Rows of `points` (all, or those listed in `subset`) as a PCL cloud (float, metres).
inline pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const Eigen::MatrixX3d& points,
                                                  const std::vector<int>* subset = nullptr) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  const std::size_t n = subset ? subset->size() : static_cast<std::size_t>(points.rows());
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Index r = subset ? (*subset)[i] : static_cast<Eigen::Index>(i);
    (*cloud)[i].x = static_cast<float>(points(r, 0));
    (*cloud)[i].y = static_cast<float>(points(r, 1));
    (*cloud)[i].z = static_cast<float>(points(r, 2));
  }
  return cloud;
}

}  // namespace varen::cleaning::detail
