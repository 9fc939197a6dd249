#include "varen/cleaning/floor_removal.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pcl_bridge.h"
#include "varen/model/stopwatch.h"
#include "voxel_grid.h"

namespace varen::cleaning {

namespace {

// Least-squares plane through the rows `rows` of `points`: unit normal and offset.
FloorPlane fit_plane(const Eigen::MatrixX3d& points, const std::vector<int>& rows) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int r : rows) mean += points.row(r).transpose();
  mean /= static_cast<double>(rows.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int r : rows) {
    const Eigen::Vector3d d = points.row(r).transpose() - mean;
    covariance += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  FloorPlane plane;
  plane.normal = solver.eigenvectors().col(0).normalized();
  plane.offset = -plane.normal.dot(mean);
  return plane;
}

double median_in_place(std::vector<double>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Robust standard deviation (1.4826 MAD) of `heights`.
double robust_sigma(std::vector<double> heights) {
  if (heights.empty()) return 0.0;
  const double centre = median_in_place(heights);
  for (double& h : heights) h = std::abs(h - centre);
  return 1.4826 * median_in_place(heights);
}

struct PlaneCandidate {
  FloorPlane plane;
  double sigma = 0.0;
  double band = 0.0;
  int in_band = 0;
  int above = 0;
  int below = 0;
};

// Refines a RANSAC plane on all points and measures its noise and band.
PlaneCandidate refine(const Eigen::MatrixX3d& points, FloorPlane plane, const FloorOptions& options) {
  PlaneCandidate candidate;
  double window = options.ransac_distance;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> rows;
    for (Eigen::Index i = 0; i < points.rows(); ++i)
      if (std::abs(plane.height(points.row(i).transpose())) < window) rows.push_back(static_cast<int>(i));
    if (rows.size() < 3) break;
    const Eigen::Vector3d previous_normal = plane.normal;
    plane = fit_plane(points, rows);
    if (plane.normal.dot(previous_normal) < 0) {
      plane.normal = -plane.normal;
      plane.offset = -plane.offset;
    }
    std::vector<double> heights;
    heights.reserve(rows.size());
    for (int r : rows) heights.push_back(plane.height(points.row(r).transpose()));
    candidate.sigma = robust_sigma(std::move(heights));
    candidate.band = std::max(options.band_sigmas * candidate.sigma, options.min_band);
    // The second pass fits the measured band only, so that the hooves inside the coarse
    // RANSAC window do not pull the plane.
    window = std::max(candidate.band, options.min_band);
  }
  candidate.plane = plane;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const double h = plane.height(points.row(i).transpose());
    if (h > candidate.band)
      ++candidate.above;
    else if (h < -candidate.band)
      ++candidate.below;
    else
      ++candidate.in_band;
  }
  return candidate;
}

// Spread between the 2nd and 98th percentiles of `values`.
double spread(std::vector<double> values) {
  if (values.size() < 2) return 0.0;
  const auto low = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 50);
  const auto high = values.begin() + static_cast<std::ptrdiff_t>(values.size() - 1 - values.size() / 50);
  std::nth_element(values.begin(), low, values.end());
  const double a = *low;
  std::nth_element(values.begin(), high, values.end());
  return *high - a;
}

// Ratio of the band's spread to the spread of the points above it, along the band's two
// principal directions (the smaller of the two); 1 when nothing stands above. Uses every
// `stride`-th point.
double band_cover(const Eigen::MatrixX3d& points, const PlaneCandidate& floor, Eigen::Index stride) {
  std::vector<Eigen::Vector3d> band, above;
  for (Eigen::Index i = 0; i < points.rows(); i += stride) {
    const Eigen::Vector3d p = points.row(i).transpose();
    const double h = floor.plane.height(p);
    if (std::abs(h) <= floor.band)
      band.push_back(p - h * floor.plane.normal);
    else if (h > floor.band)
      above.push_back(p - h * floor.plane.normal);
  }
  if (above.size() < 2) return 1.0;
  if (band.size() < 2) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : band) mean += p;
  mean /= static_cast<double>(band.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : band) covariance += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  double cover = std::numeric_limits<double>::infinity();
  for (int axis : {1, 2}) {
    const Eigen::Vector3d direction = solver.eigenvectors().col(axis);
    std::vector<double> band_values, above_values;
    for (const auto& p : band) band_values.push_back(direction.dot(p));
    for (const auto& p : above) above_values.push_back(direction.dot(p));
    const double above_spread = spread(std::move(above_values));
    if (above_spread > 0) cover = std::min(cover, spread(std::move(band_values)) / above_spread);
  }
  return std::isfinite(cover) ? cover : 1.0;
}

// Band points standing under a raised body (hoof walls, legs): see the header.
std::vector<char> feet_mask(const Eigen::MatrixX3d& points, const std::vector<double>& heights,
                            const PlaneCandidate& floor, const FloorOptions& options) {
  const Eigen::Index n = points.rows();
  std::vector<char> is_foot(static_cast<std::size_t>(n), 0);
  if (options.foot_min_support <= 0 || options.foot_radius <= 0) return is_foot;
  const Eigen::Vector3d up = floor.plane.normal;
  std::vector<int> probe;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = heights[static_cast<std::size_t>(i)];
    if (h > floor.band && h <= floor.band + options.foot_probe_height) probe.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(probe.size()) < options.foot_min_support) return is_foot;
  Eigen::MatrixX3d projected(static_cast<Eigen::Index>(probe.size()), 3);
  for (std::size_t k = 0; k < probe.size(); ++k) {
    const Eigen::Vector3d p = points.row(probe[k]).transpose();
    projected.row(static_cast<Eigen::Index>(k)) = (p - heights[static_cast<std::size_t>(probe[k])] * up).transpose();
  }
  const detail::VoxelGrid grid(projected, options.foot_radius);
  const double radius2 = options.foot_radius * options.foot_radius;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = heights[static_cast<std::size_t>(i)];
    if (std::abs(h) > floor.band) continue;
    const Eigen::Vector3d q = points.row(i).transpose() - h * up;
    const Eigen::Vector3i c = (q / options.foot_radius).array().floor().cast<int>();
    int support = 0;
    for (int dx = -1; dx <= 1 && support < options.foot_min_support; ++dx)
      for (int dy = -1; dy <= 1 && support < options.foot_min_support; ++dy)
        for (int dz = -1; dz <= 1 && support < options.foot_min_support; ++dz) {
          const int v = grid.find(c + Eigen::Vector3i(dx, dy, dz));
          if (v < 0) continue;
          for (int m = grid.member_offsets()[v]; m < grid.member_offsets()[v + 1]; ++m)
            if ((projected.row(grid.members()[m]).transpose() - q).squaredNorm() <= radius2) ++support;
        }
    if (support >= options.foot_min_support) is_foot[static_cast<std::size_t>(i)] = 1;
  }
  return is_foot;
}

}  // namespace

FloorResult remove_floor(const model::PointCloud& cloud, const FloorOptions& options) {
  const model::Stopwatch start;
  FloorResult result;
  const Eigen::Index n = cloud.size();
  auto keep_all = [&](const std::string& reason) {
    result.found = false;
    result.reason = reason;
    result.kept.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) result.kept[static_cast<std::size_t>(i)] = static_cast<int>(i);
    result.seconds = start.seconds();
    return result;
  };
  if (n < 3) return keep_all("fewer than 3 points");

  const bool up_given = options.up.norm() > 0;
  const Eigen::Vector3d up = up_given ? options.up.normalized() : Eigen::Vector3d::Zero();
  // A strided sample keeps every camera's share of the frame and is deterministic.
  const Eigen::Index stride =
      std::max<Eigen::Index>(1, (n + options.ransac_sample_points - 1) / std::max(1, options.ransac_sample_points));
  std::vector<int> sample;
  for (Eigen::Index i = 0; i < n; i += stride) sample.push_back(static_cast<int>(i));

  std::string reason = "no plane found";
  for (int attempt = 0; attempt < options.max_planes && sample.size() >= 3; ++attempt) {
    auto pcl_sample = detail::to_pcl(cloud.points, &sample);
    pcl::SACSegmentation<pcl::PointXYZ> segmentation;
    segmentation.setOptimizeCoefficients(false);
    segmentation.setMethodType(pcl::SAC_RANSAC);
    segmentation.setDistanceThreshold(options.ransac_distance);
    segmentation.setMaxIterations(options.ransac_iterations);
    if (up_given) {
      segmentation.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
      segmentation.setAxis(up.cast<float>());
      segmentation.setEpsAngle(options.max_tilt);
    } else {
      segmentation.setModelType(pcl::SACMODEL_PLANE);
    }
    segmentation.setInputCloud(pcl_sample);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    segmentation.segment(inliers, coefficients);
    if (inliers.indices.size() < 3 || coefficients.values.size() != 4) break;

    FloorPlane plane;
    plane.normal = Eigen::Vector3d(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
    const double norm = plane.normal.norm();
    if (!(norm > 0)) break;
    plane.normal /= norm;
    plane.offset = coefficients.values[3] / norm;
    PlaneCandidate candidate = refine(cloud.points, plane, options);
    const bool flip = candidate.below > candidate.above;
    if (flip) {
      candidate.plane.normal = -candidate.plane.normal;
      candidate.plane.offset = -candidate.plane.offset;
      std::swap(candidate.above, candidate.below);
    }
    const double fraction = static_cast<double>(candidate.in_band) / static_cast<double>(n);
    const double below_fraction = static_cast<double>(candidate.below) / static_cast<double>(n);
    const double cover = band_cover(cloud.points, candidate, stride);
    if (fraction >= options.min_floor_fraction && below_fraction <= options.max_below_fraction &&
        cover >= options.min_cover) {
      result.found = true;
      result.plane = candidate.plane;
      result.noise_sigma = candidate.sigma;
      result.band_height = candidate.band;
      result.inlier_fraction = fraction;
      std::vector<double> heights(static_cast<std::size_t>(n));
      for (Eigen::Index i = 0; i < n; ++i)
        heights[static_cast<std::size_t>(i)] = candidate.plane.height(cloud.points.row(i).transpose());
      const std::vector<char> is_foot = feet_mask(cloud.points, heights, candidate, options);
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::size_t s = static_cast<std::size_t>(i);
        if (heights[s] > candidate.band) {
          result.kept.push_back(static_cast<int>(i));
        } else if (heights[s] < -candidate.band) {
          ++result.removed_below;
        } else if (is_foot[s]) {
          result.kept.push_back(static_cast<int>(i));
          ++result.feet_kept;
        } else {
          ++result.removed_band;
        }
      }
      result.seconds = start.seconds();
      return result;
    }
    char text[300];
    std::snprintf(text, sizeof(text),
                  "the largest plane holds %.1f%% of the points (a floor: >= %.1f%%), has %.1f%% below it "
                  "(a floor: <= %.1f%%) and covers %.2f of the spread of what stands on it (a floor: >= %.2f)",
                  100 * fraction, 100 * options.min_floor_fraction, 100 * below_fraction,
                  100 * options.max_below_fraction, cover, options.min_cover);
    if (attempt == 0) reason = text;
    // Try the next largest plane: drop this one's inliers from the sample.
    std::vector<char> is_inlier(sample.size(), 0);
    for (int k : inliers.indices) is_inlier[static_cast<std::size_t>(k)] = 1;
    std::vector<int> rest;
    for (std::size_t k = 0; k < sample.size(); ++k)
      if (!is_inlier[k]) rest.push_back(sample[k]);
    sample.swap(rest);
  }
  return keep_all(reason);
}

}  // namespace varen::cleaning
