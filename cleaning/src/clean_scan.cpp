#include "varen/cleaning/clean_scan.h"

#include <cstdio>

#include "varen/cleaning/point_selection.h"
#include "varen/model/error.h"
#include "varen/model/option_error.h"
#include "varen/model/stopwatch.h"

namespace varen::cleaning {

const char* point_fate_name(PointFate fate) {
  switch (fate) {
    case PointFate::Kept:
      return "kept";
    case PointFate::Floor:
      return "floor";
    case PointFate::BelowFloor:
      return "below_floor";
    case PointFate::OtherCluster:
      return "other_cluster";
    case PointFate::Handler:
      return "handler";
    case PointFate::Rope:
      return "rope";
    case PointFate::Detached:
      return "detached";
    case PointFate::PriorMismatch:
      return "prior_mismatch";
    case PointFate::Outlier:
      return "outlier";
  }
  return "unknown";
}

namespace {

// Marks every raw point of `input` (raw indices) that is not in `kept` (indices into input).
void mark_removed(std::vector<PointFate>& fate, const std::vector<int>& input, const std::vector<int>& kept,
                  PointFate removed_as) {
  std::vector<char> stays(input.size(), 0);
  for (int k : kept) stays[static_cast<std::size_t>(k)] = 1;
  for (std::size_t i = 0; i < input.size(); ++i)
    if (!stays[i]) fate[static_cast<std::size_t>(input[i])] = removed_as;
}

std::string format_metres(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g m", value);
  return text;
}

}  // namespace

CleanResult clean_scan(const model::PointCloud& raw, const CleanOptions& options) {
  const model::Stopwatch start;
  const std::string& source = options.source;
  if (raw.empty()) throw file_error(source, "the scan has no points");
  model::validate_point_cloud(raw, source);
  const Eigen::Vector3d extent = raw.points.colwise().maxCoeff() - raw.points.colwise().minCoeff();
  const double diagonal = extent.norm();
  // The units are to blame only when the scan read in the other units would have a horse's size.
  if (diagonal > options.max_scan_extent) {
    const Error error = file_error(source, "the scan spans " + format_metres(diagonal) + ", more than the " +
                                               format_metres(options.max_scan_extent) + " a capture volume can hold");
    if (options.units != model::Units::Metres || diagonal / 1000.0 > options.max_scan_extent) throw error;
    throw OptionError(Error(std::string(error.what()) + ": is it in millimetres read as metres?"), "units",
                      "mm or auto");
  }
  if (diagonal < options.min_scan_extent) {
    if (options.units != model::Units::Millimetres || diagonal * 1000.0 < options.min_scan_extent)
      throw file_error(source, "the scan is degenerate: all its points lie within " + format_metres(diagonal) +
                                   ", less than the " + format_metres(options.min_scan_extent) + " a horse needs");
    throw OptionError(file_error(source, "the scan spans only " + format_metres(diagonal) + ", less than the " +
                                             format_metres(options.min_scan_extent) +
                                             " a horse needs: is it in metres read as millimetres?"),
                      "units", "m or auto");
  }

  CleanResult result;
  result.raw_points = static_cast<int>(raw.size());
  result.fate.assign(static_cast<std::size_t>(raw.size()), PointFate::Kept);

  // Floor.
  result.floor = remove_floor(raw, options.floor);
  std::vector<int> alive = result.floor.kept;  // raw indices
  if (result.floor.found) {
    std::vector<char> stays(result.fate.size(), 0);
    for (int k : alive) stays[static_cast<std::size_t>(k)] = 1;
    for (std::size_t i = 0; i < result.fate.size(); ++i)
      if (!stays[i])
        result.fate[i] = result.floor.plane.height(raw.points.row(static_cast<Eigen::Index>(i)).transpose()) <
                                 -result.floor.band_height
                             ? PointFate::BelowFloor
                             : PointFate::Floor;
    if (static_cast<int>(alive.size()) < options.resample.points && !options.resample.allow_fewer)
      throw file_error(source, "only " + std::to_string(alive.size()) + " of " + std::to_string(raw.size()) +
                                   " points lie above the floor, fewer than the " +
                                   std::to_string(options.resample.points) + " requested: an all-floor scan?");
  } else {
    result.warnings.emplace_back("no_floor",
                                 "no floor plane found (" + result.floor.reason + "); the floor step was skipped");
  }

  // Horse cluster.
  model::PointCloud current = select_points(raw, alive);
  result.clusters = cluster_points(current, options.clusters);
  if (result.clusters.horse_cluster < 0) {
    const double largest = result.clusters.clusters.empty()
                               ? 0.0
                               : (result.clusters.clusters[0].max - result.clusters.clusters[0].min).norm();
    throw file_error(source, "no cluster has a horse's size (bounding-box diagonal between " +
                                 format_metres(options.clusters.min_horse_extent) + " and " +
                                 format_metres(options.clusters.max_horse_extent) + "; the largest of " +
                                 std::to_string(result.clusters.clusters.size()) + " spans " + format_metres(largest) +
                                 ")");
  }
  mark_removed(result.fate, alive, result.clusters.kept, PointFate::OtherCluster);
  alive = compose_indices(alive, result.clusters.kept);
  current = select_points(raw, alive);

  // Handler and rope.
  result.handler = remove_handler(current, options.handler, options.prior ? &*options.prior : nullptr, options.threads);
  for (std::size_t i = 0; i < alive.size(); ++i) {
    PointFate& fate = result.fate[static_cast<std::size_t>(alive[i])];
    switch (result.handler.removal[i]) {
      case HandlerRemoval::None:
        break;
      case HandlerRemoval::Body:
        fate = PointFate::Handler;
        break;
      case HandlerRemoval::Bridge:
      case HandlerRemoval::Stub:
        fate = PointFate::Rope;
        break;
      case HandlerRemoval::Detached:
        fate = PointFate::Detached;
        break;
      case HandlerRemoval::Prior:
        fate = PointFate::PriorMismatch;
        break;
    }
  }
  alive = compose_indices(alive, result.handler.kept);
  current = select_points(raw, alive);

  // Outliers.
  result.outliers = remove_statistical_outliers(current, options.outliers);
  mark_removed(result.fate, alive, result.outliers.kept, PointFate::Outlier);
  alive = compose_indices(alive, result.outliers.kept);
  current = select_points(raw, alive);
  result.horse_points = static_cast<int>(alive.size());

  // Resampling and normals.
  result.resample = resample_evenly(current, options.resample);
  result.source_indices = compose_indices(alive, result.resample.kept);
  result.cloud = select_points(raw, result.source_indices);
  if (!raw.has_normals()) {
    const model::Stopwatch normals_start;
    // The evenly spread output is its own reference: its spacing is what the normals should
    // resolve, and it is a fifth of the cleaned points to search.
    result.cloud.normals = estimate_normals(result.cloud, result.cloud, options.normals, options.threads);
    result.normals_estimated = true;
    result.normals_seconds = normals_start.seconds();
  }
  result.seconds = start.seconds();
  return result;
}

}  // namespace varen::cleaning
