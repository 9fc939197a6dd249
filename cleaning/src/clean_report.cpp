#include "varen/cleaning/clean_report.h"

#include <algorithm>

namespace varen::cleaning {

namespace {

constexpr double kMillimetresPerMetre = 1000.0;

nlohmann::json vector_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
nlohmann::json millimetres_json(const Eigen::Vector3d& metres) { return vector_json(kMillimetresPerMetre * metres); }

}  // namespace

nlohmann::json clean_report(const CleanResult& result, int max_clusters) {
  nlohmann::json report;
  report["raw_points"] = result.raw_points;
  report["horse_points"] = result.horse_points;
  report["points"] = static_cast<int>(result.cloud.size());
  report["seconds"] = result.seconds;
  report["warnings"] = nlohmann::json::array();
  for (const auto& [name, message] : result.warnings)
    report["warnings"].push_back({{"name", name}, {"message", message}});

  nlohmann::json removed = nlohmann::json::object();
  for (PointFate fate : {PointFate::Floor, PointFate::BelowFloor, PointFate::OtherCluster, PointFate::Handler,
                         PointFate::Rope, PointFate::Detached, PointFate::PriorMismatch, PointFate::Outlier})
    removed[point_fate_name(fate)] = std::count(result.fate.begin(), result.fate.end(), fate);
  report["removed"] = removed;

  const FloorResult& floor = result.floor;
  report["floor"] = {{"found", floor.found},
                     {"reason", floor.reason},
                     {"normal", vector_json(floor.plane.normal)},
                     {"offset_mm", kMillimetresPerMetre * floor.plane.offset},
                     {"noise_sigma_mm", kMillimetresPerMetre * floor.noise_sigma},
                     {"band_height_mm", kMillimetresPerMetre * floor.band_height},
                     {"inlier_fraction", floor.inlier_fraction},
                     {"feet_kept", floor.feet_kept},
                     {"seconds", floor.seconds}};

  nlohmann::json largest = nlohmann::json::array();
  const int shown = std::min<int>(max_clusters, static_cast<int>(result.clusters.clusters.size()));
  for (int c = 0; c < shown; ++c) {
    const ClusterSummary& s = result.clusters.clusters[static_cast<std::size_t>(c)];
    largest.push_back({{"points", s.points},
                       {"min_mm", millimetres_json(s.min)},
                       {"max_mm", millimetres_json(s.max)},
                       {"horse_like", s.horse_like}});
  }
  report["clusters"] = {{"count", result.clusters.clusters.size()},
                        {"horse_cluster", result.clusters.horse_cluster},
                        {"largest", largest},
                        {"seconds", result.clusters.seconds}};

  const HandlerResult& handler = result.handler;
  report["handler"] = {{"voxels", handler.voxels},
                       {"thin_voxels", handler.thin_voxels},
                       {"bodies", handler.bodies},
                       {"bridges", handler.bridges},
                       {"removed_stubs", handler.removed_stubs},
                       {"removed_detached", handler.removed_detached},
                       {"used_prior", handler.used_prior},
                       {"seconds", handler.seconds}};
  report["outliers"] = {{"seconds", result.outliers.seconds}};
  report["resample"] = {{"voxel_size_mm", kMillimetresPerMetre * result.resample.voxel_size},
                        {"occupied_voxels", result.resample.occupied_voxels},
                        {"seconds", result.resample.seconds}};
  report["normals"] = {{"estimated", result.normals_estimated}, {"seconds", result.normals_seconds}};
  return report;
}

}  // namespace varen::cleaning
