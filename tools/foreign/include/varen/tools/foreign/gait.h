#pragma once
// Gaits of the foreign horse as analytic cycles keyed by its bone names
// (share/configs/foreign_gaits.json): each channel turns one bone about one axis of the rest frame
// by  mean + amplitude * wave(2 pi (harmonic * phase + offset)),  in degrees, where the phase runs
// 0..1 `cycles` times over a sequence. Leg channels are written once per limb kind ("fore",
// "hind") and played on each leg with that leg's offset, so a gait is its footfall pattern plus
// one set of joint curves.
//
// Waves: "sine" is sin; "swing" is max(0, cos): non-zero only while the leg's sine rises, i.e.
// while the leg swings forward, which is when the knee, hock and fetlock fold.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/tools/foreign/skeleton.h"

namespace varen::tools {

enum class GaitWave { kSine, kSwing };

struct GaitChannel {
  std::string bone;  // Full bone name (leg channels: the part after "fore_left_").
  int axis = 2;      // 0, 1, 2: the rest frame's x, y, z.
  double mean_deg = 0.0;
  double amplitude_deg = 0.0;
  double offset = 0.0;    // Phase offset, in cycles.
  double harmonic = 1.0;  // Oscillations per cycle.
  GaitWave wave = GaitWave::kSine;
};

struct ForeignGait {
  std::string name;
  double cycles = 1.0;  // Strides over a sequence.
  // Each leg's line from its top joint (scapula head, hip) to its toe swings through at least
  // +-this (degrees) from its rest direction over a stride: the gait's stated range.
  double limb_swing_deg = 0.0;
  std::map<std::string, double> leg_offsets;  // "fore_left", ... -> phase offset, in cycles.
  std::vector<GaitChannel> fore, hind;        // Played on every foreleg / hind leg.
  std::vector<GaitChannel> channels;          // Trunk, neck, head, ears, tail.
};

using ForeignGaitLibrary = std::map<std::string, ForeignGait>;

// Throws varen::Error naming the file and the key: invalid JSON, a missing field, an unknown axis
// or wave, a leg other than fore_left, fore_right, hind_left, hind_right.
ForeignGaitLibrary read_foreign_gaits(const std::string& path);

// share/configs/foreign_gaits.json of the source tree ($VAREN_FOREIGN_GAITS overrides it).
std::string default_foreign_gaits_path();

// B x 3 local axis-angles (radians) of `gait` at `phase` (0..1 is one stride). Throws
// varen::Error naming the gait and the bone when a channel names a bone the skeleton lacks.
Eigen::MatrixX3d foreign_gait_pose(const ForeignGait& gait, const ForeignSkeleton& skeleton, double phase);

// The same at frame `frame` of `frames` of a sequence (the sequence covers `gait.cycles` strides).
Eigen::MatrixX3d foreign_gait_frame(const ForeignGait& gait, const ForeignSkeleton& skeleton, int frame, int frames);

// Angle (degrees, about +z, positive forward) of the line from `top_bone`'s head to the toe
// (`hoof_bone`'s tail) in pose `rotations`, relative to the same line at rest.
double limb_swing_angle(const ForeignSkeleton& skeleton, const Eigen::MatrixX3d& rotations, const std::string& top_bone,
                        const std::string& hoof_bone);

}  // namespace varen::tools
