#include "varen/tools/foreign/gait.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/io/json_fields.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"

namespace varen::tools {
namespace {

namespace jf = model::json_fields;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
const char* const kLegs[] = {"fore_left", "fore_right", "hind_left", "hind_right"};

double optional_number(const nlohmann::json& object, const std::string& key, double fallback,
                       const std::string& path, const std::string& source) {
  const auto found = object.find(key);
  return found == object.end() ? fallback : jf::number(*found, jf::join(path, key), source);
}

GaitChannel read_channel(const nlohmann::json& value, const std::string& path, const std::string& source) {
  GaitChannel channel;
  channel.bone = jf::text(jf::member(value, "bone", path, source), jf::join(path, "bone"), source);
  const std::string axis = jf::text(jf::member(value, "axis", path, source), jf::join(path, "axis"), source);
  if (axis != "x" && axis != "y" && axis != "z") throw key_error(source, jf::join(path, "axis"), "expected x, y or z, got '" + axis + "'");
  channel.axis = axis[0] - 'x';
  channel.mean_deg = optional_number(value, "mean", 0.0, path, source);
  channel.amplitude_deg = optional_number(value, "amplitude", 0.0, path, source);
  channel.offset = optional_number(value, "offset", 0.0, path, source);
  channel.harmonic = optional_number(value, "harmonic", 1.0, path, source);
  const auto wave = value.find("wave");
  if (wave != value.end()) {
    const std::string name = jf::text(*wave, jf::join(path, "wave"), source);
    if (name == "swing") {
      channel.wave = GaitWave::kSwing;
    } else if (name != "sine") {
      throw key_error(source, jf::join(path, "wave"), "expected sine or swing, got '" + name + "'");
    }
  }
  return channel;
}

std::vector<GaitChannel> read_channels(const nlohmann::json& gait, const std::string& key, const std::string& path,
                                       const std::string& source) {
  std::vector<GaitChannel> channels;
  const auto found = gait.find(key);
  if (found == gait.end()) return channels;
  const std::string here = jf::join(path, key);
  jf::array(*found, here, source);
  for (size_t i = 0; i < found->size(); ++i) {
    channels.push_back(read_channel((*found)[i], here + "[" + std::to_string(i) + "]", source));
  }
  return channels;
}

double wave_value(const GaitChannel& channel, double phase) {
  const double angle = 2.0 * kPi * (channel.harmonic * phase + channel.offset);
  const double wave = channel.wave == GaitWave::kSine ? std::sin(angle) : std::max(0.0, std::cos(angle));
  return (channel.mean_deg + channel.amplitude_deg * wave) * kDegree;
}

void play(const ForeignGait& gait, const ForeignSkeleton& skeleton, const GaitChannel& channel,
          const std::string& bone, double phase, Eigen::MatrixX3d& rotations) {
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
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  const nlohmann::json& gaits = jf::member(root, "gaits", "", path);
  if (!gaits.is_object() || gaits.empty()) throw key_error(path, "gaits", "expected a non-empty object");
  ForeignGaitLibrary library;
  for (const auto& [name, value] : gaits.items()) {
    const std::string here = "gaits." + name;
    ForeignGait gait;
    gait.name = name;
    gait.cycles = optional_number(value, "cycles", 1.0, here, path);
    if (gait.cycles <= 0.0) throw key_error(path, here + ".cycles", "expected a positive number");
    gait.limb_swing_deg = optional_number(value, "limb_swing_degrees", 0.0, here, path);
    const auto offsets = value.find("leg_offsets");
    if (offsets != value.end()) {
      if (!offsets->is_object()) throw key_error(path, here + ".leg_offsets", "expected an object");
      for (const auto& [leg, offset] : offsets->items()) {
        if (std::find(std::begin(kLegs), std::end(kLegs), leg) == std::end(kLegs)) {
          throw key_error(path, here + ".leg_offsets." + leg, "expected fore_left, fore_right, hind_left or hind_right");
        }
        gait.leg_offsets[leg] = jf::number(offset, here + ".leg_offsets." + leg, path);
      }
    }
    gait.fore = read_channels(value, "fore", here, path);
    gait.hind = read_channels(value, "hind", here, path);
    gait.channels = read_channels(value, "channels", here, path);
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

double limb_swing_angle(const ForeignSkeleton& skeleton, const Eigen::MatrixX3d& rotations,
                        const std::string& top_bone, const std::string& hoof_bone) {
  const int top = skeleton.index(top_bone), hoof = skeleton.index(hoof_bone);
  const std::vector<Eigen::Isometry3d> transforms = foreign_bone_transforms(skeleton, rotations);
  const ForeignBone& t = skeleton.bones[static_cast<size_t>(top)];
  const ForeignBone& h = skeleton.bones[static_cast<size_t>(hoof)];
  const Eigen::Vector3d rest = h.tail - t.head;
  const Eigen::Vector3d posed = transforms[static_cast<size_t>(hoof)] * h.tail - transforms[static_cast<size_t>(top)] * t.head;
  const double rest_angle = std::atan2(rest.x(), -rest.y());
  const double posed_angle = std::atan2(posed.x(), -posed.y());
  return (posed_angle - rest_angle) / kDegree;
}

}  // namespace varen::tools
