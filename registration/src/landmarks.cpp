#include "varen/registration/landmarks.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"

namespace varen::registration {
namespace {

using nlohmann::json;

json parse_json_file(const std::string& path) {
  const std::string text = read_file(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
}

double unit_scale(const json& document, const std::string& path) {
  if (!document.contains("units")) return 1.0;
  const json& units = document["units"];
  if (units == "m") return 1.0;
  if (units == "mm") return 1e-3;
  throw key_error(path, "units", "expected \"m\" or \"mm\", got " + units.dump());
}

Landmarks parse_landmark_set(const json& entries, double scale, const std::string& path, const std::string& key,
                             const model::BodyModel* model) {
  if (!entries.is_object()) throw key_error(path, key, "expected an object of name -> [x, y, z]");
  Landmarks landmarks;
  for (const auto& [name, value] : entries.items()) {
    const std::string field = key + "." + name;
    if (model && !model->landmarks.count(name)) {
      try {
        model->landmark_vertex(name);  // Throws the message that lists the known names.
      } catch (const Error& error) {
        throw key_error(path, field, error.what());
      }
    }
    if (!value.is_array() || value.size() != 3) throw key_error(path, field, "expected [x, y, z], got " + value.dump());
    Eigen::Vector3d point;
    for (int c = 0; c < 3; ++c) {
      if (!value[c].is_number()) throw key_error(path, field, "expected three numbers, got " + value.dump());
      point[c] = value[c].get<double>() * scale;
      if (!std::isfinite(point[c])) throw key_error(path, field, "coordinate is not finite");
    }
    landmarks[name] = point;
  }
  return landmarks;
}

}  // namespace

Landmarks read_landmarks(const std::string& path, const model::BodyModel* model) {
  const json document = parse_json_file(path);
  if (!document.is_object() || !document.contains("landmarks"))
    throw key_error(path, "landmarks", "missing (expected { \"units\": ..., \"landmarks\": { name: [x, y, z] } })");
  return parse_landmark_set(document["landmarks"], unit_scale(document, path), path, "landmarks", model);
}

std::map<std::string, Landmarks> read_sequence_landmarks(const std::string& path, const model::BodyModel* model) {
  const json document = parse_json_file(path);
  if (!document.is_object() || !document.contains("frames") || !document["frames"].is_object())
    throw key_error(path, "frames", "missing (expected { \"units\": ..., \"frames\": { stem: { name: [x, y, z] } } })");
  const double scale = unit_scale(document, path);
  std::map<std::string, Landmarks> frames;
  for (const auto& [stem, entries] : document["frames"].items())
    frames[stem] = parse_landmark_set(entries, scale, path, "frames." + stem, model);
  return frames;
}

void write_landmarks(const std::string& path, const Landmarks& landmarks) {
  json document;
  document["units"] = "m";
  document["landmarks"] = json::object();
  for (const auto& [name, point] : landmarks) document["landmarks"][name] = {point.x(), point.y(), point.z()};
  write_file_atomically(path, document.dump(2) + "\n");
}

void write_sequence_landmarks(const std::string& path, const std::map<std::string, Landmarks>& frames) {
  json document;
  document["units"] = "m";
  document["frames"] = json::object();
  for (const auto& [stem, landmarks] : frames) {
    document["frames"][stem] = json::object();
    for (const auto& [name, point] : landmarks) document["frames"][stem][name] = {point.x(), point.y(), point.z()};
  }
  write_file_atomically(path, document.dump(2) + "\n");
}

}  // namespace varen::registration
