#include "varen/cleaning/box_postclean.h"

#include <cmath>
#include <cstdio>

#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "varen/model/spatial/triangle_tree.h"
#include "varen/model/stopwatch.h"

namespace varen::cleaning {

PostcleanResult postclean_scan(const model::PointCloud& scan, const model::TriangleMesh& registration,
                               const model::BodyModel& model, const PostcleanOptions& options) {
  const model::Stopwatch start;
  if (scan.empty()) throw file_error(options.source, "the scan has no points");
  model::validate_point_cloud(scan, options.source);
  model::validate_mesh(registration, options.registration_source);
  PostcleanResult result;
  result.boxes = part_boxes(registration, model, options);
  if (registration.num_faces() == 0)
    throw file_error(options.registration_source,
                     "the registration has no faces: scan-to-mesh distances need a surface");
  const int n = static_cast<int>(scan.size());
  const int box_count = static_cast<int>(result.boxes.size());
  // One bit per box and point: the per-box counts then come without a shared counter.
  if (box_count > 32) throw Error("postclean: at most 32 box groups are supported, got " + std::to_string(box_count));
  std::vector<std::uint32_t> inside(static_cast<std::size_t>(n), 0);
  model::parallel_for(n, options.threads, [&](int i) {
    const Eigen::Vector3d p = scan.points.row(i).transpose();
    std::uint32_t bits = 0;
    for (int b = 0; b < box_count; ++b)
      if (result.boxes[static_cast<std::size_t>(b)].contains(p)) bits |= 1u << b;
    inside[static_cast<std::size_t>(i)] = bits;
  });
  result.box_points.assign(static_cast<std::size_t>(box_count), 0);
  std::vector<int> in_boxes;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t bits = inside[static_cast<std::size_t>(i)];
    if (bits == 0) continue;
    in_boxes.push_back(i);
    for (int b = 0; b < box_count; ++b)
      if (bits & (1u << b)) ++result.box_points[static_cast<std::size_t>(b)];
  }
  result.inside_boxes = static_cast<int>(in_boxes.size());

  const model::TriangleTree tree(registration.vertices, registration.faces);
  std::vector<double> distances(in_boxes.size(), 0.0);
  model::parallel_for(result.inside_boxes, options.threads, [&](int k) {
    const Eigen::Vector3d p = scan.points.row(in_boxes[static_cast<std::size_t>(k)]).transpose();
    distances[static_cast<std::size_t>(k)] = std::sqrt(tree.squared_distance(p));
  });
  result.kept_mask.assign(static_cast<std::size_t>(n), 0);
  for (std::size_t k = 0; k < in_boxes.size(); ++k) {
    if (distances[k] > result.max_distance || result.farthest_point < 0) {
      result.max_distance = distances[k];
      result.farthest_point = in_boxes[k];
    }
    if (distances[k] > options.max_point_distance) {
      ++result.removed_by_distance;
      continue;
    }
    result.kept_mask[static_cast<std::size_t>(in_boxes[k])] = 1;
    result.kept.push_back(in_boxes[k]);
    result.distances.push_back(distances[k]);
  }
  if (in_boxes.empty()) {
    result.flagged = true;
    result.flag_reason = "no scan point lies inside a box: is the registration in the scan's frame and units?";
  } else if (result.max_distance > options.max_distance_threshold) {
    char text[160];
    std::snprintf(text, sizeof(text), "scan point %d lies %.4g m from the registration, more than the %.4g m threshold",
                  result.farthest_point, result.max_distance, options.max_distance_threshold);
    result.flagged = true;
    result.flag_reason = text;
  }
  result.seconds = start.seconds();
  return result;
}

}  // namespace varen::cleaning
