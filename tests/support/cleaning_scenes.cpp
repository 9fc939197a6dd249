#include "support/cleaning_scenes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "varen/model/math_constants.h"

namespace varen::testing {

namespace {

using model::kPi;

// Two unit vectors completing `axis` (unit) to an orthonormal frame.
void complete_frame(const Eigen::Vector3d& axis, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d helper = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = axis.cross(helper).normalized();
  v = axis.cross(u);
}

int sample_count(double area, double spacing, std::mt19937_64& random) {
  std::poisson_distribution<int> count(area / (spacing * spacing));
  return count(random);
}

}  // namespace

int TaggedScene::part(const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<int>(it - names.begin());
  names.push_back(name);
  return static_cast<int>(names.size()) - 1;
}

void TaggedScene::cylinder(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                           double spacing, double noise) {
  const int id = part(name);
  const Eigen::Vector3d axis = (b - a).normalized();
  Eigen::Vector3d u, v;
  complete_frame(axis, u, v);
  const double length = (b - a).norm();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = sample_count(2 * kPi * radius * length, spacing, random);
  for (int i = 0; i < n; ++i) {
    const double t = unit(random) * length, phi = unit(random) * 2 * kPi;
    const Eigen::Vector3d radial = std::cos(phi) * u + std::sin(phi) * v;
    points.push_back(a + t * axis + (radius + noise * gauss(random)) * radial);
    parts.push_back(id);
  }
}

void TaggedScene::capsule(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          double spacing, double noise) {
  cylinder(name, a, b, radius, spacing, noise);
  const int id = part(name);
  const Eigen::Vector3d axis = (b - a).normalized();
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = sample_count(4 * kPi * radius * radius, spacing, random);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(gauss(random), gauss(random), gauss(random));
    d.normalize();
    const Eigen::Vector3d end = d.dot(axis) >= 0 ? b : a;
    points.push_back(end + (radius + noise * gauss(random)) * d);
    parts.push_back(id);
  }
}

void TaggedScene::rectangle(const std::string& name, const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                            const Eigen::Vector3d& v, double spacing, double noise) {
  const int id = part(name);
  const Eigen::Vector3d normal = u.cross(v).normalized();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = sample_count(u.cross(v).norm(), spacing, random);
  for (int i = 0; i < n; ++i) {
    points.push_back(origin + unit(random) * u + unit(random) * v + noise * gauss(random) * normal);
    parts.push_back(id);
  }
}

void TaggedScene::open_box(const std::string& name, const Eigen::Vector3d& bottom_centre, const Eigen::Vector3d& size,
                           double spacing, double noise) {
  const Eigen::Vector3d x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  const Eigen::Vector3d corner = bottom_centre - 0.5 * x - 0.5 * z;
  rectangle(name, corner, x, y, spacing, noise);
  rectangle(name, corner + z, x, y, spacing, noise);
  rectangle(name, corner, z, y, spacing, noise);
  rectangle(name, corner + x, z, y, spacing, noise);
  rectangle(name, corner + y, x, z, spacing, noise);
}

model::PointCloud TaggedScene::cloud() const {
  model::PointCloud out;
  out.points.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) out.points.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return out;
}

void TaggedScene::transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  for (auto& p : points) p = rotation * p + translation;
}

std::vector<int> TaggedScene::indices_of(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  std::vector<int> out;
  if (it == names.end()) return out;
  const int id = static_cast<int>(it - names.begin());
  for (std::size_t i = 0; i < parts.size(); ++i)
    if (parts[i] == id) out.push_back(static_cast<int>(i));
  return out;
}

double fraction_kept(const std::vector<int>& subset, const std::vector<int>& kept) {
  if (subset.empty()) return 1.0;
  std::size_t hits = 0;
  for (int i : subset)
    if (std::binary_search(kept.begin(), kept.end(), i)) ++hits;
  return static_cast<double>(hits) / static_cast<double>(subset.size());
}

}  // namespace varen::testing
