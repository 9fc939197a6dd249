#include "varen/tools/simulator/scanner_rig.h"

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/math_constants.h"

namespace varen::tools {
namespace {

using model::kPi;

CameraPod aimed_pod(const std::string& name, const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                    const Eigen::Vector3d& up_hint, const ScannerRigOptions& options) {
  CameraPod pod;
  pod.name = name;
  pod.position = position;
  const Eigen::Vector3d forward = (target - position).normalized();
  const Eigen::Vector3d right = forward.cross(up_hint).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  pod.rotation.col(0) = right;
  pod.rotation.col(1) = down;
  pod.rotation.col(2) = forward;
  pod.width = options.image_width;
  pod.height = options.image_height;
  pod.fx = 0.5 * options.image_width / std::tan(0.5 * options.horizontal_fov_degrees * kPi / 180.0);
  pod.fy = pod.fx;
  pod.cx = 0.5 * options.image_width;
  pod.cy = 0.5 * options.image_height;
  return pod;
}

}  // namespace

Eigen::Vector3d CameraPod::ray_direction(int column, int row) const {
  const Eigen::Vector3d camera((column + 0.5 - cx) / fx, (row + 0.5 - cy) / fy, 1.0);
  return (rotation * camera).normalized();
}

std::vector<CameraPod> make_scanner_rig(const ScannerRigOptions& options, const Eigen::Vector3d& volume_center,
                                        const Eigen::Vector3d& target) {
  if (options.ring_pods < 0 || options.overhead_pods < 0 || options.ring_pods + options.overhead_pods == 0) {
    throw Error("scanner rig: need at least one pod (ring_pods = " + std::to_string(options.ring_pods) +
                ", overhead_pods = " + std::to_string(options.overhead_pods) + ")");
  }
  if (!(options.volume_length > 0) || !(options.volume_width > 0) || options.image_width < 1 ||
      options.image_height < 1 || !(options.horizontal_fov_degrees > 0 && options.horizontal_fov_degrees < 180)) {
    throw Error("scanner rig: the volume size, image size and field of view must be positive (fov below 180 degrees)");
  }
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  std::vector<CameraPod> pods;
  const double a = 0.5 * options.volume_length + options.ring_margin;
  const double b = 0.5 * options.volume_width + options.ring_margin;
  for (int i = 0; i < options.ring_pods; ++i) {
    // Half a step off the axes, so no pod looks straight along the horse's spine.
    const double angle = 2.0 * kPi * (i + 0.5) / options.ring_pods;
    const double height = i % 2 == 0 ? options.min_height : options.max_height;
    const Eigen::Vector3d position = volume_center + Eigen::Vector3d(a * std::cos(angle), height, b * std::sin(angle));
    pods.push_back(aimed_pod("ring-" + std::to_string(i), position, target, up, options));
  }
  for (int i = 0; i < options.overhead_pods; ++i) {
    const double offset =
        options.overhead_pods == 1 ? 0.0 : options.overhead_spacing * (i / (options.overhead_pods - 1.0) - 0.5);
    const Eigen::Vector3d position = volume_center + Eigen::Vector3d(offset, options.overhead_height, 0.0);
    // Looking down, "up" in the image is the volume's length axis.
    pods.push_back(aimed_pod("overhead-" + std::to_string(i), position, target, Eigen::Vector3d::UnitX(), options));
  }
  return pods;
}

std::vector<CameraPod> scale_ray_grid(const std::vector<CameraPod>& pods, double factor) {
  if (!(factor > 0)) throw Error("scanner rig: the ray grid scale must be positive, got " + std::to_string(factor));
  std::vector<CameraPod> scaled = pods;
  for (CameraPod& pod : scaled) {
    const int width = std::max(1, static_cast<int>(std::lround(pod.width * factor)));
    const int height = std::max(1, static_cast<int>(std::lround(pod.height * factor)));
    const double sx = static_cast<double>(width) / pod.width;
    const double sy = static_cast<double>(height) / pod.height;
    pod.fx *= sx;
    pod.cx *= sx;
    pod.fy *= sy;
    pod.cy *= sy;
    pod.width = width;
    pod.height = height;
  }
  return scaled;
}

nlohmann::json rig_to_json(const std::vector<CameraPod>& pods) {
  nlohmann::json list = nlohmann::json::array();
  for (const CameraPod& pod : pods) {
    nlohmann::json rotation = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rotation.push_back({pod.rotation(r, 0), pod.rotation(r, 1), pod.rotation(r, 2)});
    list.push_back({{"name", pod.name},
                    {"position", {pod.position.x(), pod.position.y(), pod.position.z()}},
                    {"rotation", rotation},
                    {"width", pod.width},
                    {"height", pod.height},
                    {"fx", pod.fx},
                    {"fy", pod.fy},
                    {"cx", pod.cx},
                    {"cy", pod.cy}});
  }
  return list;
}

}  // namespace varen::tools
