#pragma once
// Where one simulated capture puts its horse, drawn from a seed: the floor's tilt (applied to the
// horse too, so it stands on the tilted floor), its heading about the vertical (facing either way),
// and the horizontal position of its footprint centre. Shared by every simulated dataset so that
// their random streams draw the same numbers in the same order.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "varen/tools/simulator/synth_random.h"

namespace varen::tools {

struct CapturePlacement {
  Eigen::Matrix3d tilt = Eigen::Matrix3d::Identity();     // Floor tilt (rotation about the origin).
  Eigen::Matrix3d heading = Eigen::Matrix3d::Identity();  // Rotation about +y.
  Eigen::Vector2d position = Eigen::Vector2d::Zero();     // Footprint centre x, z (metres).
};

// Tilt from random_floor_tilt(max_tilt_degrees, capture_seed); heading uniform in
// +-max_heading_degrees about +x or -x; position uniform in +-max_placement (metres) per axis. Draws
// four numbers from `random`, in that order.
CapturePlacement random_capture_placement(double max_tilt_degrees, double max_heading_degrees, double max_placement,
                                          std::uint64_t capture_seed, SynthRandom& random);

// "<prefix><index>" with the index zero-padded to `digits` ("horse_007", "frame_000012").
std::string numbered_name(const char* prefix, int index, int digits);

}  // namespace varen::tools
