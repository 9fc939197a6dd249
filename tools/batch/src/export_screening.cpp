#include "varen/tools/batch/export_screening.h"

#include <algorithm>

#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "varen/model/spatial/triangle_tree.h"

namespace varen::tools {

FitReach fit_reach(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, const model::PointCloud& scan,
                   double far_point_distance, int threads) {
  if (faces.rows() == 0) throw Error("fit_reach: the registration has no faces: distances need a surface");
  FitReach reach;
  reach.far_point_distance = far_point_distance;
  reach.points = static_cast<int>(scan.size());
  if (reach.points == 0) return reach;
  const model::TriangleTree tree(vertices, faces);
  const double limit = far_point_distance * far_point_distance;
  std::vector<unsigned char> far(static_cast<std::size_t>(reach.points), 0);
  model::parallel_for(reach.points, threads, [&](long long i) {
    far[static_cast<std::size_t>(i)] = tree.squared_distance(scan.points.row(i).transpose()) > limit ? 1 : 0;
  });
  reach.far_points = static_cast<int>(std::count(far.begin(), far.end(), 1));
  reach.far_fraction = static_cast<double>(reach.far_points) / reach.points;
  return reach;
}

nlohmann::json fit_reach_json(const FitReach& reach) {
  return {{"far_point_mm", 1e3 * reach.far_point_distance},
          {"points", reach.points},
          {"far_points", reach.far_points},
          {"far_fraction", reach.far_fraction}};
}

std::vector<std::string> withhold_reasons(const std::vector<std::string>& flags, const ExportScreening& screening) {
  std::vector<std::string> reasons;
  for (const std::string& flag : flags) {
    const bool withheld = std::find(screening.withheld_flags.begin(), screening.withheld_flags.end(), flag) !=
                          screening.withheld_flags.end();
    // A short scan cannot fill a row, whatever export_flagged says.
    if ((withheld && !screening.export_flagged) || flag == kTooFewPointsFlag)
      if (std::find(reasons.begin(), reasons.end(), flag) == reasons.end()) reasons.push_back(flag);
  }
  return reasons;
}

}  // namespace varen::tools
