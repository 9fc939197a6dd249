#include "varen/cleaning/point_selection.h"

namespace varen::cleaning {

model::PointCloud select_points(const model::PointCloud& cloud, const std::vector<int>& indices) {
  model::PointCloud out;
  const Eigen::Index n = static_cast<Eigen::Index>(indices.size());
  out.points.resize(n, 3);
  if (cloud.has_normals()) out.normals.resize(n, 3);
  if (cloud.has_colors()) out.colors.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int r = indices[static_cast<std::size_t>(i)];
    out.points.row(i) = cloud.points.row(r);
    if (cloud.has_normals()) out.normals.row(i) = cloud.normals.row(r);
    if (cloud.has_colors()) out.colors.row(i) = cloud.colors.row(r);
  }
  return out;
}

std::vector<int> compose_indices(const std::vector<int>& outer, const std::vector<int>& inner) {
  std::vector<int> out(inner.size());
  for (std::size_t i = 0; i < inner.size(); ++i) out[i] = outer[static_cast<std::size_t>(inner[i])];
  return out;
}

}  // namespace varen::cleaning
