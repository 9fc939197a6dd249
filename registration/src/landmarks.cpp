#include "varen/registration/landmarks.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/config_names.h"
#include "varen/model/io/json_config.h"

namespace varen::registration {
namespace {

using model::JsonField;
using nlohmann::json;

double unit_scale(const JsonField& document) {
  if (!document.has("units")) return 1.0;
  return document["units"].name_of<double>({{"m", 1.0}, {"mm", 1e-3}}, "units");
}

Landmarks parse_landmark_set(const JsonField& entries, double scale, const model::BodyModel* model) {
  if (!entries.value().is_object()) throw entries.error("expected an object of name -> [x, y, z]");
  Landmarks landmarks;
  for (const auto& [name, value] : entries.members()) {
    const bool placed = model == nullptr || model::config_landmark(*model, name, value.source(), value.path());
    if (!value.value().is_array() || value.value().size() != 3)
      throw value.error("expected [x, y, z], got " + value.value().dump());
    Eigen::Vector3d point;
    for (int c = 0; c < 3; ++c) {
      point[c] = value[static_cast<size_t>(c)].number() * scale;
      if (!std::isfinite(point[c])) throw value.error("coordinate is not finite");
    }
    if (placed) landmarks[name] = point;
  }
  return landmarks;
}

json landmark_set_json(const Landmarks& landmarks, double units_per_metre) {
  json set = json::object();
  for (const auto& [name, point] : landmarks) {
    const Eigen::Vector3d scaled = units_per_metre * point;
    set[name] = {scaled.x(), scaled.y(), scaled.z()};
  }
  return set;
}

const char* units_text(LandmarkUnits units) { return units == LandmarkUnits::Millimetres ? "mm" : "m"; }
double units_per_metre(LandmarkUnits units) { return units == LandmarkUnits::Millimetres ? 1e3 : 1.0; }

}  // namespace

Landmarks parse_landmarks(const json& document, const std::string& source, const model::BodyModel* model) {
  const JsonField root(document, source);
  if (!document.is_object() || !document.contains("landmarks"))
    throw key_error(source, "landmarks", "missing (expected { \"units\": ..., \"landmarks\": { name: [x, y, z] } })");
  root.expect_keys({"units", "landmarks"});
  return parse_landmark_set(root["landmarks"], unit_scale(root), model);
}

Landmarks read_landmarks(const std::string& path, const model::BodyModel* model) {
  return parse_landmarks(model::read_json_file(path), path, model);
}

std::map<std::string, Landmarks> read_sequence_landmarks(const std::string& path, const model::BodyModel* model) {
  const json document = model::read_json_file(path);
  const JsonField root(document, path);
  if (!document.is_object() || !document.contains("frames") || !document["frames"].is_object())
    throw key_error(path, "frames", "missing (expected { \"units\": ..., \"frames\": { stem: { name: [x, y, z] } } })");
  root.expect_keys({"units", "frames"});
  const double scale = unit_scale(root);
  std::map<std::string, Landmarks> frames;
  for (const auto& [stem, entries] : root["frames"].members()) frames[stem] = parse_landmark_set(entries, scale, model);
  return frames;
}

void write_landmarks(const std::string& path, const Landmarks& landmarks, LandmarkUnits units) {
  json document;
  document["units"] = units_text(units);
  document["landmarks"] = landmark_set_json(landmarks, units_per_metre(units));
  write_file_atomically(path, document.dump(2) + "\n");
}

void write_sequence_landmarks(const std::string& path, const std::map<std::string, Landmarks>& frames) {
  json document;
  document["units"] = "m";
  document["frames"] = json::object();
  for (const auto& [stem, landmarks] : frames) document["frames"][stem] = landmark_set_json(landmarks, 1.0);
  write_file_atomically(path, document.dump(2) + "\n");
}

void set_sequence_frame_landmarks(const std::string& path, const std::string& stem, const Landmarks& landmarks,
                                  LandmarkUnits units, const model::BodyModel* model) {
  json document = {{"units", units_text(units)}, {"frames", json::object()}};
  if (std::filesystem::exists(path)) {
    read_sequence_landmarks(path, model);
    // Edited as parsed JSON, not through metres, so the other entries keep their exact numbers.
    document = model::read_json_file(path);
  }
  const bool millimetres = document.value("units", "m") == "mm";
  document["frames"][stem] = landmark_set_json(landmarks, millimetres ? 1e3 : 1.0);
  write_file_atomically(path, document.dump(2) + "\n");
}

}  // namespace varen::registration
