#include "varen/tools/foreign/gait.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"

namespace varen::tools {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
const char* const kLegs[] = {"fore_left", "fore_right", "hind_left", "hind_right"};

double optional_number(const model::JsonField& object, const std::string& key, double fallback) {
  return object.has(key) ? object[key].number() : fallback;
}

GaitChannel read_channel(const model::JsonField& value) {
  value.expect_keys({"bone", "axis", "mean", "amplitude", "offset", "harmonic", "wave"});
  GaitChannel channel;
  channel.bone = value["bone"].text();
  channel.axis = value["axis"].name_of<int>({{"x", 0}, {"y", 1}, {"z", 2}}, "axis");
  channel.mean_deg = optional_number(value, "mean", 0.0);
  channel.amplitude_deg = optional_number(value, "amplitude", 0.0);
  channel.offset = optional_number(value, "offset", 0.0);
  channel.harmonic = optional_number(value, "harmonic", 1.0);
  if (value.has("wave"))
    channel.wave = value["wave"].name_of<GaitWave>({{"sine", GaitWave::kSine}, {"swing", GaitWave::kSwing}}, "wave");
  return channel;
}

std::vector<GaitChannel> read_channels(const model::JsonField& gait, const std::string& key) {
  std::vector<GaitChannel> channels;
  if (!gait.has(key)) return channels;
  for (const model::JsonField& channel : gait[key].elements()) channels.push_back(read_channel(channel));
  return channels;
}

double wave_value(const GaitChannel& channel, double phase) {
  const double angle = 2.0 * kPi * (channel.harmonic * phase + channel.offset);
  const double wave = channel.wave == GaitWave::kSine ? std::sin(angle) : std::max(0.0, std::cos(angle));
  return (channel.mean_deg + channel.amplitude_deg * wave) * kDegree;
}

void play(const ForeignGait& gait, const ForeignSkeleton& skeleton, const GaitChannel& channel, const std::string& bone,
          double phase, Eigen::MatrixX3d& rotations) {
  int index = -1;
  try {
    index = skeleton.index(bone);
  } catch (const Error& error) {
    throw Error("gait '" + gait.name + "': " + error.what());
  }
  rotations(index, channel.axis) += wave_value(channel, phase);
}

}  // namespace

ForeignGaitLibrary read_foreign_gaits(const std::string& path) {
  const nlohmann::json document = model::read_json_file(path);
  const model::JsonField root(document, path);
  root.expect_keys({"description", "units", "gaits"});
  const model::JsonField gaits = root["gaits"];
  if (gaits.members().empty()) throw gaits.error("expected a non-empty object");
  ForeignGaitLibrary library;
  for (const auto& [name, value] : gaits.members()) {
    value.expect_keys({"cycles", "limb_swing_degrees", "leg_offsets", "fore", "hind", "channels"});
    ForeignGait gait;
    gait.name = name;
    gait.cycles = optional_number(value, "cycles", 1.0);
    if (gait.cycles <= 0.0) throw value["cycles"].error("expected a positive number");
    gait.limb_swing_deg = optional_number(value, "limb_swing_degrees", 0.0);
    if (value.has("leg_offsets")) {
      const model::JsonField offsets = value["leg_offsets"];
      offsets.expect_keys({std::begin(kLegs), std::end(kLegs)});
      for (const auto& [leg, offset] : offsets.members()) gait.leg_offsets[leg] = offset.number();
    }
    gait.fore = read_channels(value, "fore");
    gait.hind = read_channels(value, "hind");
    gait.channels = read_channels(value, "channels");
    library[name] = gait;
  }
  return library;
}

std::string default_foreign_gaits_path() {
  if (const char* path = std::getenv("VAREN_FOREIGN_GAITS")) return path;
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "foreign_gaits.json").string();
}

Eigen::MatrixX3d foreign_gait_pose(const ForeignGait& gait, const ForeignSkeleton& skeleton, double phase) {
  Eigen::MatrixX3d rotations = Eigen::MatrixX3d::Zero(skeleton.size(), 3);
  for (const GaitChannel& channel : gait.channels) play(gait, skeleton, channel, channel.bone, phase, rotations);
  for (const char* leg : kLegs) {
    const auto offset = gait.leg_offsets.find(leg);
    const double leg_phase = phase + (offset == gait.leg_offsets.end() ? 0.0 : offset->second);
    const bool fore = std::string(leg).rfind("fore", 0) == 0;
    for (const GaitChannel& channel : fore ? gait.fore : gait.hind) {
      play(gait, skeleton, channel, std::string(leg) + "_" + channel.bone, leg_phase, rotations);
    }
  }
  // Axis-angles from per-axis angles: exact for the single-axis channels the legs use, and a
  // close small-angle composition for the rare bone turned about two axes.
  return rotations;
}

Eigen::MatrixX3d foreign_gait_frame(const ForeignGait& gait, const ForeignSkeleton& skeleton, int frame, int frames) {
  const double phase = frames <= 1 ? 0.0 : gait.cycles * static_cast<double>(frame) / static_cast<double>(frames);
  return foreign_gait_pose(gait, skeleton, phase);
}

double limb_swing_angle(const ForeignSkeleton& skeleton, const Eigen::MatrixX3d& rotations, const std::string& top_bone,
                        const std::string& hoof_bone) {
  const int top = skeleton.index(top_bone), hoof = skeleton.index(hoof_bone);
  const std::vector<Eigen::Isometry3d> transforms = foreign_bone_transforms(skeleton, rotations);
  const ForeignBone& t = skeleton.bones[static_cast<size_t>(top)];
  const ForeignBone& h = skeleton.bones[static_cast<size_t>(hoof)];
  const Eigen::Vector3d rest = h.tail - t.head;
  const Eigen::Vector3d posed =
      transforms[static_cast<size_t>(hoof)] * h.tail - transforms[static_cast<size_t>(top)] * t.head;
  const double rest_angle = std::atan2(rest.x(), -rest.y());
  const double posed_angle = std::atan2(posed.x(), -posed.y());
  return (posed_angle - rest_angle) / kDegree;
}

}  // namespace varen::tools
