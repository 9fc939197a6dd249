#include "varen/tools/render/heat_map.h"

#include <algorithm>
#include <cmath>

#include "varen/model/error.h"

namespace varen::tools {

std::vector<std::pair<double, Eigen::Vector3d>> heat_map_stops() {
  return {{0.00, {0.19, 0.29, 0.75}},
          {0.25, {0.25, 0.66, 0.92}},
          {0.50, {0.52, 0.82, 0.40}},
          {0.75, {0.98, 0.76, 0.20}},
          {1.00, {0.82, 0.12, 0.10}}};
}

Eigen::Vector3d heat_map_color(double t) {
  static const std::vector<std::pair<double, Eigen::Vector3d>> stops = heat_map_stops();
  if (!(t > 0.0)) return stops.front().second;
  if (t >= 1.0) return stops.back().second;
  size_t i = 1;
  while (stops[i].first < t) ++i;
  const double s = (t - stops[i - 1].first) / (stops[i].first - stops[i - 1].first);
  return (1.0 - s) * stops[i - 1].second + s * stops[i].second;
}

Eigen::MatrixX3d heat_map_colors(const Eigen::VectorXd& values, double clip) {
  if (!(clip > 0.0)) throw Error("heat_map_colors: the clip value must be positive, got " + std::to_string(clip));
  Eigen::MatrixX3d colors(values.size(), 3);
  for (Eigen::Index i = 0; i < values.size(); ++i) colors.row(i) = heat_map_color(values(i) / clip).transpose();
  return colors;
}

}  // namespace varen::tools
