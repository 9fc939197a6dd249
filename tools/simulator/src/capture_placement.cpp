#include "varen/tools/simulator/capture_placement.h"

#include <Eigen/Geometry>
#include <cstdio>

#include "varen/model/math_constants.h"
#include "varen/tools/simulator/capture_layout.h"

namespace varen::tools {

CapturePlacement random_capture_placement(double max_tilt_degrees, double max_heading_degrees, double max_placement,
                                          std::uint64_t capture_seed, SynthRandom& random) {
  constexpr double kDegree = model::kPi / 180.0;
  CapturePlacement placement;
  placement.tilt = random_floor_tilt(max_tilt_degrees, capture_seed);
  const double flip = random.uniform() < 0.5 ? model::kPi : 0.0;
  const double heading = flip + random.uniform(-1.0, 1.0) * max_heading_degrees * kDegree;
  placement.heading = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
  placement.position = Eigen::Vector2d(random.uniform(-1.0, 1.0), random.uniform(-1.0, 1.0)) * max_placement;
  return placement;
}

std::string numbered_name(const char* prefix, int index, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%s%0*d", prefix, digits, index);
  return buffer;
}

}  // namespace varen::tools
