#pragma once
// Analytic scenes with known answers for the cleaning tests and benchmarks: surfaces sampled
// uniformly by area with a given spacing, each point tagged with the part it came from.

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::testing {

// A point set under construction; `parts[i]` names the part of point i by index into `names`.
struct TaggedScene {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> parts;
  std::vector<std::string> names;
  std::mt19937_64 random{7};

  // Index of part `name`, added when new.
  int part(const std::string& name);
  // Uniform samples (about area / spacing^2) on each surface, with Gaussian noise `noise`
  // (metres) along the local normal.
  void capsule(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
               double spacing, double noise = 0.0);
  // Cylinder side only (open ends).
  void cylinder(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                double spacing, double noise = 0.0);
  // The five faces of a box standing on its bottom face: `centre` is the bottom face centre,
  // `size` = (x, y, z) extents with y vertical.
  void open_box(const std::string& name, const Eigen::Vector3d& bottom_centre, const Eigen::Vector3d& size,
                double spacing, double noise = 0.0);
  // A rectangle with corner `origin` and edges `u`, `v`; noise along u x v.
  void rectangle(const std::string& name, const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                 const Eigen::Vector3d& v, double spacing, double noise = 0.0);

  model::PointCloud cloud() const;
  // Applies a rigid motion to every point.
  void transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);
  // Indices of the points of part `name`.
  std::vector<int> indices_of(const std::string& name) const;
};

// Fraction of the points in `subset` (indices) that are also in `kept` (ascending indices).
double fraction_kept(const std::vector<int>& subset, const std::vector<int>& kept);

}  // namespace varen::testing
