#pragma once
// Floor removal: the dominant supporting plane of the scene (RANSAC, PCL SACSegmentation) and
// the band of points on it, without the hooves that stand on it.
//
// Frame: the scan's own (metres). The plane is n . x + d = 0 with n the unit up direction, so
// n . x + d is a point's height above the floor.
//
// The band is measured, not fixed: its top is `band_sigmas` times the robust (MAD) noise of
// the plane's inliers. Points inside the band are floor, except where they sit at the foot of
// a raised body: a band point is kept when at least `foot_min_support` points of the layer just
// above the band (up to `foot_probe_height`) lie within `foot_radius` of it across the plane,
// i.e. under a hoof wall or a leg that continues upwards. Points far below the band cannot be
// seen through a floor and are removed as well.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

struct FloorOptions {
  // Up direction in the scan frame. Zero (default): detected as the normal of the dominant
  // floor-like plane. Given (e.g. from `--up 0,1,0`), it restricts the search to planes within
  // `max_tilt` of it, for scenes with a larger plane than the floor, such as a wall. Either
  // way the sign of the floor normal is the side that holds the scene.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  // With `up` given: the largest angle (radians) between the floor normal and `up`.
  double max_tilt = 0.17;
  // RANSAC inlier distance (metres). Only finds the plane: the band comes from the noise.
  double ransac_distance = 0.01;
  int ransac_iterations = 400;
  // RANSAC runs on at most this many points, drawn deterministically from the scan.
  int ransac_sample_points = 20000;
  // Planes tried before giving up when the largest one is not floor-like (e.g. a wall).
  int max_planes = 3;
  // A floor holds at least this fraction of the scan's points in its band.
  double min_floor_fraction = 0.05;
  // ... at most this fraction of all points lies below its band (nothing is seen through a
  // floor; a plane cutting through the scene has much on both sides) ...
  double max_below_fraction = 0.02;
  // ... and its band spreads, along both of its principal directions, over at least this
  // fraction of the spread of the points above it (a floor reaches around what stands on it;
  // the plane tangent to a convex body holds a narrow strip).
  double min_cover = 0.7;
  // Band top in units of the measured noise (robust standard deviation of inlier heights).
  double band_sigmas = 4.0;
  // Lower bound of the band top (metres), for almost noise-free floors.
  double min_band = 0.002;
  // Feet rescue: the layer above the band that is probed for hoof walls (metres).
  double foot_probe_height = 0.02;
  // Feet rescue: radius across the plane (metres) within which the probe layer must continue
  // a band point upwards. About the band height (hoof walls lean at most ~45 degrees) plus the
  // point spacing.
  double foot_radius = 0.012;
  // Feet rescue: probe points needed within `foot_radius`; rejects lone noise points.
  int foot_min_support = 3;
};

struct FloorPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // Unit up direction.
  double offset = 0.0;                                // d in n . x + d = 0 (metres).
  double height(const Eigen::Vector3d& x) const { return normal.dot(x) + offset; }
};

struct FloorResult {
  bool found = false;  // false: no floor-like plane; every point is kept.
  std::string reason;  // Why no floor was found (empty when found).
  FloorPlane plane;
  double noise_sigma = 0.0;      // Robust standard deviation of inlier heights (metres).
  double band_height = 0.0;      // Top of the removed band (metres above the plane).
  double inlier_fraction = 0.0;  // Fraction of all points in the band.
  std::vector<int> kept;         // Ascending indices of the input points that remain.
  int removed_band = 0;          // Points removed on or just above the plane.
  int removed_below = 0;         // Points removed below the band.
  int feet_kept = 0;             // Band points kept at the foot of a raised body.
  double seconds = 0.0;
};

// Finds the floor of `cloud` and removes it. Never throws on content: a scan without a floor
// gives found == false with a reason; an all-floor scan gives an empty `kept`.
FloorResult remove_floor(const model::PointCloud& cloud, const FloorOptions& options = {});

}  // namespace varen::cleaning
