#include "varen/model/io/model_preparation.h"

#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/json_config.h"
#include "varen/model/low_res_faces.h"
#include "varen/model/model_frame.h"

namespace varen::model {
namespace {

// A layout whose low-resolution prefix the file does not record.
struct KnownPrefix {
  int vertices = 0;
  std::vector<std::string> parts;
  int low_res_vertices = 0;
};

struct ModelConventions {
  AxisDetectionOptions axes;
  std::vector<KnownPrefix> prefixes;
};

ModelConventions read_conventions(const std::string& path) {
  const nlohmann::json document = read_json_file(path);
  const JsonField root(document, path);
  root.expect_keys({"varen_names", "axes", "low_res_prefix"});
  if (root.has("varen_names")) root["varen_names"].texts();
  ModelConventions conventions;
  const JsonField axes = root["axes"];
  axes.expect_keys({"up", "forward", "max_axis_angle_deg"});
  for (const char* key : {"up", "forward"}) axes[key].expect_keys({"from", "to"});
  conventions.axes.up_from = axes["up"]["from"].texts();
  conventions.axes.up_to = axes["up"]["to"].texts();
  conventions.axes.forward_from = axes["forward"]["from"].texts();
  conventions.axes.forward_to = axes["forward"]["to"].texts();
  if (axes.has("max_axis_angle_deg")) {
    conventions.axes.max_axis_angle_deg = axes["max_axis_angle_deg"].number();
    if (conventions.axes.max_axis_angle_deg <= 0.0 || conventions.axes.max_axis_angle_deg >= 45.0)
      throw axes["max_axis_angle_deg"].error("expected degrees in (0, 45)");
  }
  for (const JsonField& entry : root["low_res_prefix"].elements()) {
    entry.expect_keys({"model", "vertices", "parts", "low_res_vertices"});
    KnownPrefix prefix{entry["vertices"].integer(), entry["parts"].texts(), entry["low_res_vertices"].integer()};
    if (prefix.low_res_vertices < 1 || prefix.low_res_vertices > prefix.vertices)
      throw entry["low_res_vertices"].error("expected 1..vertices");
    conventions.prefixes.push_back(prefix);
  }
  return conventions;
}

bool matches(const BodyModel& model, const KnownPrefix& prefix) {
  if (model.num_vertices() != prefix.vertices) return false;
  for (const std::string& part : prefix.parts)
    if (!model.parts.count(part)) return false;
  return true;
}

void set_low_res_prefix(BodyModel& model, int prefix, const std::string& source) {
  if (prefix < 1 || prefix > model.num_vertices())
    throw file_error(source, "low-resolution prefix " + std::to_string(prefix) + " outside [1, " +
                                 std::to_string(model.num_vertices()) + "]");
  const bool faces_fit = model.faces_low.rows() > 0 && model.low_res_vertex_count == prefix;
  model.low_res_vertex_count = prefix;
  if (!faces_fit) model.faces_low = prefix == model.num_vertices() ? Eigen::MatrixX3i()
                                                                    : derive_low_res_faces(model.v_template,
                                                                                           model.faces, prefix);
}

Eigen::Vector3d canonical_vector(const JsonField& field) {
  field.expect_keys({"forward", "up", "right"});
  const auto component = [&](const char* key) { return field.has(key) ? field[key].number() : 0.0; };
  return Eigen::Vector3d(component("forward"), component("up"), component("right"));
}

LandmarkRule parse_rule(const std::string& name, const JsonField& field) {
  field.expect_keys({"parts", "extreme", "near", "vertex"});
  LandmarkRule rule;
  rule.name = name;
  if (field.has("parts")) rule.parts = field["parts"].texts();
  const int kinds = static_cast<int>(field.has("extreme")) + field.has("near") + field.has("vertex");
  if (kinds != 1) throw field.error("expected exactly one of extreme, near, vertex");
  if (field.has("extreme")) {
    rule.kind = LandmarkRule::Kind::Extreme;
    rule.direction = canonical_vector(field["extreme"]);
    if (rule.direction.norm() < 1e-9) throw field["extreme"].error("expected a non-zero direction");
    rule.direction.normalize();
  } else if (field.has("near")) {
    rule.kind = LandmarkRule::Kind::Near;
    const JsonField near = field["near"];
    near.expect_keys({"joints", "offset"});
    double total = 0.0;
    for (const auto& [joint, weight] : near["joints"].members()) {
      rule.joints.emplace_back(joint, weight.number());
      total += weight.number();
    }
    if (rule.joints.empty() || std::abs(total - 1.0) > 1e-9)
      throw near["joints"].error("expected joint weights summing to 1");
    if (near.has("offset")) rule.offset = canonical_vector(near["offset"]);
  } else {
    rule.kind = LandmarkRule::Kind::Vertex;
    for (const auto& [model_name, id] : field["vertex"].members()) rule.vertices[model_name] = id.integer();
    if (rule.vertices.empty()) throw field["vertex"].error("expected model name -> vertex id");
  }
  return rule;
}

}  // namespace

std::string shipped_model_conventions_path() {
  return std::string(VAREN_SOURCE_DIR) + "/share/configs/model_conventions.json";
}

std::string shipped_landmark_rules_path() { return std::string(VAREN_SOURCE_DIR) + "/share/configs/landmarks.json"; }

std::vector<LandmarkRule> read_landmark_rules(const std::string& path) {
  const nlohmann::json document = read_json_file(path);
  const JsonField root(document, path);
  root.expect_keys({"landmarks"});
  std::vector<LandmarkRule> rules;
  for (const auto& [name, field] : root["landmarks"].members()) rules.push_back(parse_rule(name, field));
  return rules;
}

void write_landmark_definitions(const std::string& path, const BodyModel& model) {
  write_landmark_definitions(path, model, model.landmarks);
}

void write_landmark_definitions(const std::string& path, const BodyModel& model,
                                const std::map<std::string, int>& landmarks) {
  nlohmann::json rules = nlohmann::json::object();
  for (const auto& [name, vertex] : landmarks) rules[name] = {{"vertex", {{model.name, vertex}}}};
  write_file_atomically(path, nlohmann::json{{"landmarks", rules}}.dump(2) + "\n");
}

PreparedModel prepare_model(BodyModel model, const std::string& source, const ModelPreparationOptions& options) {
  const std::string conventions_path =
      options.conventions_path.empty() ? shipped_model_conventions_path() : options.conventions_path;
  const ModelConventions conventions = read_conventions(conventions_path);
  PreparedModel prepared;

  if (options.low_res_vertices > 0) {
    set_low_res_prefix(model, options.low_res_vertices, source);
  } else if (model.low_res_vertex_count == model.num_vertices()) {
    for (const KnownPrefix& prefix : conventions.prefixes)
      if (matches(model, prefix)) set_low_res_prefix(model, prefix.low_res_vertices, source);
  }

  std::optional<ModelAxes> axes;
  if (!options.axes.empty()) {
    axes = parse_model_axes(options.axes, "--model-axes");
    prepared.axes_origin = "option";
  } else if (!model.declared_axes.empty()) {
    axes = parse_model_axes(model.declared_axes, source + ": key 'meta.axes'");
    prepared.axes_origin = "file";
  } else if ((axes = detect_model_axes(model, conventions.axes, source))) {
    prepared.axes_origin = "detected";
  } else {
    axes = canonical_axes();
    prepared.axes_origin = "assumed";
  }
  model.declared_axes.clear();
  if (*axes != canonical_axes()) model = rotate_model(model, canonical_rotation(*axes));

  prepared.landmark_rules_path =
      options.landmark_definitions.empty() ? shipped_landmark_rules_path() : options.landmark_definitions;
  // Extreme and near rules are directions and offsets in the canonical frame: meaningless for a
  // model whose frame was only assumed, so such a model gets the vertex rules alone.
  std::vector<LandmarkRule> rules;
  for (LandmarkRule& rule : read_landmark_rules(prepared.landmark_rules_path)) {
    if (prepared.axes_origin == "assumed" && rule.kind != LandmarkRule::Kind::Vertex) {
      prepared.direction_rules_skipped = true;
      continue;
    }
    rules.push_back(std::move(rule));
  }
  const LandmarkResolution resolution =
      resolve_landmarks(model, rules, !options.landmark_definitions.empty(), prepared.landmark_rules_path);
  model.landmarks.clear();
  for (const auto& [name, landmark] : resolution.landmarks) {
    model.landmarks[name] = landmark.vertex;
    prepared.landmark_origins[name] = landmark.origin;
  }
  prepared.skipped_landmarks.insert(prepared.skipped_landmarks.end(), resolution.skipped.begin(),
                                    resolution.skipped.end());
  model.validate(source);
  prepared.model = std::move(model);
  return prepared;
}

}  // namespace varen::model
