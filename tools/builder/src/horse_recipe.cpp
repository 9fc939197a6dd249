#include "varen/tools/builder/horse_recipe.h"

#include <algorithm>
#include <cmath>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

using nlohmann::json;

const json& require(const json& object, const std::string& key, const std::string& source, const std::string& path) {
  if (!object.is_object() || !object.contains(key)) throw key_error(source, path + key, "missing");
  return object.at(key);
}

double number(const json& value, const std::string& source, const std::string& key) {
  if (!value.is_number() || !std::isfinite(value.get<double>())) throw key_error(source, key, "expected a finite number");
  return value.get<double>();
}

double number_or(const json& object, const std::string& key, double fallback, const std::string& source,
                 const std::string& path) {
  if (!object.contains(key)) return fallback;
  return number(object.at(key), source, path + key);
}

Eigen::Vector3d vector3(const json& value, const std::string& source, const std::string& key) {
  if (!value.is_array() || value.size() != 3) throw key_error(source, key, "expected [x, y, z]");
  return {number(value[0], source, key), number(value[1], source, key), number(value[2], source, key)};
}

Eigen::Vector3d mirrored(const Eigen::Vector3d& point) { return {point.x(), point.y(), -point.z()}; }

// Left/right counterpart of a joint name ("LFLeg1" <-> "RFLeg1"); names without a side map to themselves.
std::string mirror_joint_name(const std::string& name, const HorseRecipe& recipe) {
  if (name.size() < 2 || (name[0] != 'L' && name[0] != 'R')) return name;
  const std::string other = std::string(1, name[0] == 'L' ? 'R' : 'L') + name.substr(1);
  return recipe.joint_index(other) >= 0 ? other : name;
}

std::string mirror_primitive_name(const std::string& name) {
  if (name.size() > 2 && name.compare(name.size() - 2, 2, "_l") == 0) return name.substr(0, name.size() - 2) + "_r";
  return name + "_mirrored";
}

void parse_joints(const json& skeleton, HorseRecipe& recipe, const std::string& source) {
  const json& joints = require(skeleton, "joints", source, "skeleton.");
  if (!joints.is_array() || joints.empty()) throw key_error(source, "skeleton.joints", "expected a non-empty array");
  // Bone ends may name later joints, so they are resolved once every position is known.
  std::vector<json> bone_targets;
  for (size_t j = 0; j < joints.size(); ++j) {
    const json& entry = joints[j];
    const std::string key = "skeleton.joints[" + std::to_string(j) + "]";
    if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string())
      throw key_error(source, key + ".name", "expected a string");
    RecipeJoint joint;
    joint.name = entry["name"].get<std::string>();
    if (recipe.joint_index(joint.name) >= 0) throw key_error(source, key + ".name", "duplicate joint '" + joint.name + "'");
    if (entry.contains("mirror_of")) {
      // The mirror image of an earlier joint: reflected position, the parent's counterpart, and
      // the counterpart of its bone end (a joint name flips side; a point is reflected).
      const std::string of = entry["mirror_of"].is_string() ? entry["mirror_of"].get<std::string>() : "";
      const int original = recipe.joint_index(of);
      if (original < 0) throw key_error(source, key + ".mirror_of", "expected the name of an earlier joint, got '" + of + "'");
      joint.position = mirrored(recipe.joints[original].position);
      const int original_parent = recipe.joints[original].parent;
      if (original_parent >= 0) {
        joint.parent = recipe.joint_index(mirror_joint_name(recipe.joints[original_parent].name, recipe));
        if (joint.parent < 0) throw key_error(source, key + ".mirror_of", "the mirrored parent must be listed before '" + joint.name + "'");
      }
      const json& target = bone_targets[original];
      if (target.is_string()) {
        const std::string name = target.get<std::string>();
        const bool sided = name.size() > 1 && (name[0] == 'L' || name[0] == 'R');
        bone_targets.push_back(sided ? json(std::string(1, name[0] == 'L' ? 'R' : 'L') + name.substr(1)) : target);
      } else {
        const Eigen::Vector3d end = mirrored(vector3(target, source, key + ".bone_to"));
        bone_targets.push_back(json::array({end.x(), end.y(), end.z()}));
      }
      recipe.joints.push_back(joint);
      continue;
    }
    const json& parent = require(entry, "parent", source, key + ".");
    if (j == 0 && !parent.is_null()) throw key_error(source, key + ".parent", "the first joint is the root: expected null");
    if (j > 0) {
      const int p = parent.is_string() ? recipe.joint_index(parent.get<std::string>()) : -1;
      if (p < 0) throw key_error(source, key + ".parent", "expected the name of an earlier joint");
      joint.parent = p;
    }
    joint.position = vector3(require(entry, "position", source, key + "."), source, key + ".position");
    recipe.joints.push_back(joint);
    bone_targets.push_back(require(entry, "bone_to", source, key + "."));
  }
  for (size_t j = 0; j < recipe.joints.size(); ++j) {
    const json& target = bone_targets[j];
    const std::string key = "skeleton.joints[" + std::to_string(j) + "].bone_to";
    if (target.is_string()) {
      const int to = recipe.joint_index(target.get<std::string>());
      if (to < 0) throw key_error(source, key, "unknown joint '" + target.get<std::string>() + "'");
      recipe.joints[j].bone_end = recipe.joints[to].position;
    } else {
      recipe.joints[j].bone_end = vector3(target, source, key);
    }
    if ((recipe.joints[j].bone_end - recipe.joints[j].position).norm() < 1e-3)
      throw key_error(source, key, "the bone of '" + recipe.joints[j].name + "' has zero length");
  }
}

Eigen::Vector3d point_or_joint(const json& value, const HorseRecipe& recipe, const std::string& source,
                               const std::string& key) {
  if (value.is_string()) {
    const int j = recipe.joint_index(value.get<std::string>());
    if (j < 0) throw key_error(source, key, "unknown joint '" + value.get<std::string>() + "'");
    return recipe.joints[j].position;
  }
  return vector3(value, source, key);
}

SkinPrimitive parse_primitive(const json& entry, const HorseRecipe& recipe, bool mirror, const std::string& source,
                              const std::string& key) {
  SkinPrimitive primitive;
  if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string())
    throw key_error(source, key + ".name", "expected a string");
  primitive.name = entry["name"].get<std::string>();
  primitive.blend = number_or(entry, "blend", 0.0, source, key + ".");
  if (primitive.blend < 0.0) throw key_error(source, key + ".blend", "expected >= 0");
  const std::string operation = entry.value("operation", std::string("union"));
  if (operation == "union") {
    primitive.operation = PrimitiveOperation::kUnion;
  } else if (operation == "subtract") {
    primitive.operation = PrimitiveOperation::kSubtract;
  } else {
    throw key_error(source, key + ".operation", "expected \"union\" or \"subtract\", got \"" + operation + "\"");
  }
  // A mirrored copy reads its joint references from the other side, then reflects explicit points.
  auto locate = [&](const char* field) {
    const json& value = require(entry, field, source, key + ".");
    if (mirror && value.is_string())
      return point_or_joint(json(mirror_joint_name(value.get<std::string>(), recipe)), recipe, source, key + "." + field);
    const Eigen::Vector3d point = point_or_joint(value, recipe, source, key + "." + field);
    return mirror && !value.is_string() ? mirrored(point) : point;
  };
  if (entry.contains("center")) {
    primitive.is_ellipsoid = true;
    primitive.from = locate("center");
    primitive.radii = vector3(require(entry, "radii", source, key + "."), source, key + ".radii");
    if (primitive.radii.minCoeff() <= 0.0) throw key_error(source, key + ".radii", "expected positive radii");
  } else {
    primitive.from = locate("from");
    primitive.to = locate("to");
    if ((primitive.to - primitive.from).norm() < 1e-4) throw key_error(source, key, "segment has zero length");
    const json& sections = require(entry, "sections", source, key + ".");
    if (!sections.is_array() || sections.empty()) throw key_error(source, key + ".sections", "expected [[t, r_sagittal, r_lateral], ...]");
    for (size_t s = 0; s < sections.size(); ++s) {
      const Eigen::Vector3d section = vector3(sections[s], source, key + ".sections[" + std::to_string(s) + "]");
      if (section.y() <= 0.0 || section.z() <= 0.0 || section.x() < 0.0 || section.x() > 1.0 ||
          (s > 0 && section.x() <= primitive.sections.back().x()))
        throw key_error(source, key + ".sections[" + std::to_string(s) + "]",
                        "expected increasing t in [0, 1] and positive radii");
      primitive.sections.push_back(section);
    }
    if (entry.contains("caps")) {
      const Eigen::Vector3d caps(number(entry["caps"].at(0), source, key + ".caps"),
                                 number(entry["caps"].at(1), source, key + ".caps"), 0.0);
      if (caps.x() <= 0.0 || caps.y() <= 0.0) throw key_error(source, key + ".caps", "expected two positive radii");
      primitive.cap_start = caps.x();
      primitive.cap_end = caps.y();
    }
  }
  if (mirror) primitive.name = mirror_primitive_name(primitive.name);
  return primitive;
}

void parse_surface(const json& surface, HorseRecipe& recipe, const std::string& source) {
  recipe.ground_blend = number_or(surface, "ground_blend", recipe.ground_blend, source, "surface.");
  const json& primitives = require(surface, "primitives", source, "surface.");
  if (!primitives.is_array() || primitives.empty()) throw key_error(source, "surface.primitives", "expected a non-empty array");
  for (size_t i = 0; i < primitives.size(); ++i) {
    const std::string key = "surface.primitives[" + std::to_string(i) + "]";
    recipe.primitives.push_back(parse_primitive(primitives[i], recipe, false, source, key));
    if (primitives[i].value("mirror", false))
      recipe.primitives.push_back(parse_primitive(primitives[i], recipe, true, source, key));
  }
}

void parse_settings(const json& recipe_json, HorseRecipe& recipe, const std::string& source) {
  if (recipe_json.contains("mesh")) {
    const json& mesh = recipe_json["mesh"];
    RecipeMeshSettings& m = recipe.mesh;
    m.mesher_angle_deg = number_or(mesh, "mesher_angle_deg", m.mesher_angle_deg, source, "mesh.");
    m.mesher_radius = number_or(mesh, "mesher_radius", m.mesher_radius, source, "mesh.");
    m.mesher_distance = number_or(mesh, "mesher_distance", m.mesher_distance, source, "mesh.");
    m.low_res_vertices = static_cast<int>(number_or(mesh, "low_res_vertices", m.low_res_vertices, source, "mesh."));
    m.remesh_iterations = static_cast<int>(number_or(mesh, "remesh_iterations", m.remesh_iterations, source, "mesh."));
    m.projection_iterations =
        static_cast<int>(number_or(mesh, "projection_iterations", m.projection_iterations, source, "mesh."));
    if (m.mesher_radius <= 0 || m.mesher_distance <= 0 || m.low_res_vertices < 100 ||
        m.remesh_iterations < 0 || m.projection_iterations < 0 || m.mesher_angle_deg <= 0 || m.mesher_angle_deg > 35)
      throw key_error(source, "mesh", "expected positive sizes, low_res_vertices >= 100 and mesher_angle_deg in (0, 35]");
  }
  if (recipe_json.contains("skinning")) {
    const json& skinning = recipe_json["skinning"];
    RecipeSkinningSettings& s = recipe.skinning;
    s.max_influences = static_cast<int>(number_or(skinning, "max_influences", s.max_influences, source, "skinning."));
    s.heat_constant = number_or(skinning, "heat_constant", s.heat_constant, source, "skinning.");
    if (s.max_influences < 1 || s.heat_constant <= 0)
      throw key_error(source, "skinning", "expected max_influences >= 1 and heat_constant > 0");
  }
  if (recipe_json.contains("regressor")) {
    const json& regressor = recipe_json["regressor"];
    RecipeRegressorSettings& r = recipe.regressor;
    r.slab_half_width = number_or(regressor, "slab_half_width", r.slab_half_width, source, "regressor.");
    r.max_radius = number_or(regressor, "max_radius", r.max_radius, source, "regressor.");
    r.max_error = number_or(regressor, "max_error", r.max_error, source, "regressor.");
    if (r.slab_half_width <= 0 || r.max_radius <= 0 || r.max_error <= 0)
      throw key_error(source, "regressor", "expected positive values");
  }
  if (recipe_json.contains("targets")) {
    const json& targets = recipe_json["targets"];
    recipe.target_withers_height = number_or(targets, "withers_height", recipe.target_withers_height, source, "targets.");
    recipe.target_body_length = number_or(targets, "body_length", recipe.target_body_length, source, "targets.");
    recipe.target_tolerance = number_or(targets, "tolerance", recipe.target_tolerance, source, "targets.");
  }
}

void parse_landmarks(const json& landmarks, HorseRecipe& recipe, const std::string& source) {
  if (!landmarks.is_object()) throw key_error(source, "landmarks", "expected an object of name -> rule");
  for (const auto& [name, rule] : landmarks.items()) {
    const std::string key = "landmarks." + name;
    RecipeLandmark landmark;
    landmark.name = name;
    if (rule.contains("part")) {
      landmark.part = rule["part"].is_string() ? rule["part"].get<std::string>() : "";
      if (recipe.joint_index(landmark.part) < 0) throw key_error(source, key + ".part", "expected a joint (part) name");
    }
    if (rule.contains("extreme")) {
      landmark.use_extreme = true;
      landmark.point = vector3(rule["extreme"], source, key + ".extreme");
      if (landmark.point.norm() < 1e-9) throw key_error(source, key + ".extreme", "expected a non-zero direction");
      landmark.point.normalize();
    } else if (rule.contains("near")) {
      landmark.point = vector3(rule["near"], source, key + ".near");
    } else {
      throw key_error(source, key, "expected \"near\": [x, y, z] or \"extreme\": [dx, dy, dz]");
    }
    recipe.landmarks.push_back(landmark);
  }
}

}  // namespace

int HorseRecipe::joint_index(const std::string& joint) const {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == joint) return static_cast<int>(j);
  return -1;
}

HorseRecipe parse_horse_recipe(const nlohmann::json& recipe_json, const std::string& source) {
  if (!recipe_json.is_object()) throw file_error(source, "expected a JSON object");
  HorseRecipe recipe;
  recipe.name = recipe_json.value("name", std::string("horse-default"));
  parse_joints(require(recipe_json, "skeleton", source, ""), recipe, source);
  parse_surface(require(recipe_json, "surface", source, ""), recipe, source);
  parse_settings(recipe_json, recipe, source);
  parse_landmarks(require(recipe_json, "landmarks", source, ""), recipe, source);
  return recipe;
}

}  // namespace varen::tools
