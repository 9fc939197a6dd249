#include "varen/cleaning/postclean_report.h"

#include <algorithm>
#include <cmath>

namespace varen::cleaning {

namespace {

constexpr double kMillimetresPerMetre = 1000.0;

nlohmann::json vector_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
nlohmann::json millimetres_json(const Eigen::Vector3d& metres) { return vector_json(kMillimetresPerMetre * metres); }

// The q-quantile of `values` (nearest rank); 0 for none.
double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return values[rank];
}

}  // namespace

nlohmann::json postclean_report(const PostcleanResult& result, const PostcleanOptions& options) {
  nlohmann::json report;
  report["input_points"] = result.kept_mask.size();
  report["kept_points"] = result.kept.size();
  report["margin_mm"] = kMillimetresPerMetre * options.margin;
  report["max_distance_threshold_mm"] = kMillimetresPerMetre * options.max_distance_threshold;
  // null: no distance cut.
  report["max_point_distance_mm"] = std::isfinite(options.max_point_distance)
                                        ? nlohmann::json(kMillimetresPerMetre * options.max_point_distance)
                                        : nlohmann::json();
  report["inside_boxes"] = result.inside_boxes;
  report["removed_by_distance"] = result.removed_by_distance;
  report["max_distance_mm"] = kMillimetresPerMetre * result.max_distance;
  report["farthest_point"] = result.farthest_point;
  report["distance_percentiles_mm"] = {{"50", kMillimetresPerMetre * quantile(result.distances, 0.5)},
                                       {"90", kMillimetresPerMetre * quantile(result.distances, 0.9)},
                                       {"99", kMillimetresPerMetre * quantile(result.distances, 0.99)}};
  report["flagged"] = result.flagged;
  report["flag_reason"] = result.flag_reason;
  report["seconds"] = result.seconds;
  report["boxes"] = nlohmann::json::array();
  for (std::size_t b = 0; b < result.boxes.size(); ++b) {
    const OrientedBox& box = result.boxes[b];
    report["boxes"].push_back(
        {{"name", box.name},
         {"points", result.box_points[b]},
         {"center_mm", millimetres_json(box.center)},
         {"axes", {vector_json(box.axes.col(0)), vector_json(box.axes.col(1)), vector_json(box.axes.col(2))}},
         {"half_extents_mm", millimetres_json(box.half_extents)}});
  }
  return report;
}

}  // namespace varen::cleaning
