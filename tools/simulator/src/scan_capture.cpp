#include "varen/tools/simulator/scan_capture.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "varen/tools/geometry/ray_caster.h"
#include "varen/tools/simulator/synth_random.h"

namespace varen::tools {
namespace {

struct Return {
  Eigen::Vector3d point;
  std::uint8_t label;
  int horse_face;
};

struct RowResult {
  std::vector<Return> returns;
  long long dropped_grazing = 0;
  long long dropped_holes = 0;
};

}  // namespace

ScanCapture capture_scan(const SceneMesh& scene, const std::vector<CameraPod>& pods,
                         const ScanCaptureOptions& options) {
  for (const CameraPod& pod : pods) {
    if (pod.width < 1 || pod.height < 1) throw Error("capture: pod '" + pod.name + "' has an empty ray grid");
  }
  const RayCaster caster(scene);
  const ScanNoiseOptions& noise = options.noise;
  const double min_cos = std::cos(noise.max_incidence_degrees * 3.14159265358979323846 / 180.0);
  const std::unordered_set<int> removed(options.removed_horse_faces.begin(), options.removed_horse_faces.end());

  // One work item per (pod, row); results land in their own slot, so the order is fixed.
  std::vector<std::pair<int, int>> items;
  for (int p = 0; p < static_cast<int>(pods.size()); ++p) {
    for (int row = 0; row < pods[p].height; ++row) items.emplace_back(p, row);
  }
  std::vector<RowResult> results(items.size());
  model::parallel_for_each_index(static_cast<int>(items.size()), options.threads, [&](int item) {
    const auto [p, row] = items[static_cast<std::size_t>(item)];
    const CameraPod& pod = pods[p];
    RowResult& result = results[static_cast<std::size_t>(item)];
    for (int column = 0; column < pod.width; ++column) {
      const Eigen::Vector3d direction = pod.ray_direction(column, row);
      const auto hit = caster.first_hit(pod.position, direction);
      if (!hit) continue;
      const PointLabel label = hit->label;
      const int horse_face = hit->horse_face;
      if (-direction.dot(hit->normal) < min_cos) {
        ++result.dropped_grazing;
        continue;
      }
      const Eigen::Vector3d surface = pod.position + hit->distance * direction;
      if (label == PointLabel::Horse) {
        bool in_hole = removed.count(horse_face) > 0;
        for (const ScanHole& hole : options.holes) {
          if (in_hole) break;
          in_hole = (surface - hole.center).squaredNorm() < hole.radius * hole.radius;
        }
        if (in_hole) {
          ++result.dropped_holes;
          continue;
        }
      }
      SynthRandom random(options.seed, {static_cast<std::uint64_t>(p), static_cast<std::uint64_t>(row),
                                        static_cast<std::uint64_t>(column)});
      const double sigma = label == PointLabel::Floor ? noise.floor_range_sigma : noise.range_sigma;
      double range = hit->distance + sigma * random.normal();
      std::uint8_t stored_label = static_cast<std::uint8_t>(label);
      if (random.uniform() < noise.outlier_fraction) {
        const double offset = random.uniform(noise.outlier_min_offset, noise.outlier_max_offset);
        range = random.uniform() < 0.5 ? std::max(0.05, range - offset) : range + offset;
        stored_label = static_cast<std::uint8_t>(PointLabel::Outlier);
      }
      if (range > noise.max_range) continue;
      result.returns.push_back({pod.position + range * direction, stored_label,
                                stored_label == static_cast<std::uint8_t>(PointLabel::Outlier) ? -1 : horse_face});
    }
  });

  ScanCapture capture;
  std::size_t total = 0;
  for (const RowResult& result : results) total += result.returns.size();
  capture.points.resize(static_cast<Eigen::Index>(total), 3);
  capture.labels.resize(static_cast<Eigen::Index>(total));
  capture.horse_faces.resize(static_cast<Eigen::Index>(total));
  capture.pods.resize(static_cast<Eigen::Index>(total));
  Eigen::Index n = 0;
  for (std::size_t item = 0; item < items.size(); ++item) {
    capture.rays += pods[items[item].first].width;
    capture.dropped_grazing += results[item].dropped_grazing;
    capture.dropped_holes += results[item].dropped_holes;
    for (const Return& r : results[item].returns) {
      capture.points.row(n) = r.point;
      capture.labels[n] = r.label;
      capture.horse_faces[n] = r.horse_face;
      capture.pods[n] = items[item].first;
      ++n;
    }
  }
  return capture;
}

}  // namespace varen::tools
