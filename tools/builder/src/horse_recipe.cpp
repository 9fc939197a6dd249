#include "varen/tools/builder/horse_recipe.h"

#include <algorithm>
#include <cmath>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"

namespace varen::tools {
namespace {

using model::JsonField;
using nlohmann::json;

double number_or(const JsonField& object, const std::string& key, double fallback) {
  return object.has(key) ? object[key].number() : fallback;
}

Eigen::Vector3d vector3(const JsonField& value) {
  if (!value.value().is_array() || value.value().size() != 3) throw value.error("expected [x, y, z]");
  return value.numbers(3);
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

void parse_joints(const JsonField& skeleton, HorseRecipe& recipe) {
  skeleton.expect_keys({"joints"});
  const JsonField joints = skeleton["joints"];
  if (!joints.value().is_array() || joints.value().empty()) throw joints.error("expected a non-empty array");
  // Bone ends may name later joints, so they are resolved once every position is known.
  std::vector<json> bone_targets;
  const std::vector<JsonField> entries = joints.elements();
  for (size_t j = 0; j < entries.size(); ++j) {
    const JsonField& entry = entries[j];
    entry.expect_keys({"name", "parent", "position", "bone_to", "mirror_of", "skin_reach"});
    RecipeJoint joint;
    joint.name = entry["name"].text();
    if (recipe.joint_index(joint.name) >= 0) throw entry["name"].error("duplicate joint '" + joint.name + "'");
    if (entry.has("mirror_of")) {
      // The mirror image of an earlier joint: reflected position, the parent's counterpart, and
      // the counterpart of its bone end (a joint name flips side; a point is reflected).
      const JsonField mirror_of = entry["mirror_of"];
      const std::string of = mirror_of.value().is_string() ? mirror_of.text() : "";
      const int original = recipe.joint_index(of);
      if (original < 0) throw mirror_of.error("expected the name of an earlier joint, got '" + of + "'");
      joint.position = mirrored(recipe.joints[original].position);
      joint.skin_reach = recipe.joints[original].skin_reach;
      const int original_parent = recipe.joints[original].parent;
      if (original_parent >= 0) {
        joint.parent = recipe.joint_index(mirror_joint_name(recipe.joints[original_parent].name, recipe));
        if (joint.parent < 0) throw mirror_of.error("the mirrored parent must be listed before '" + joint.name + "'");
      }
      const json& target = bone_targets[original];
      if (target.is_string()) {
        const std::string name = target.get<std::string>();
        const bool sided = name.size() > 1 && (name[0] == 'L' || name[0] == 'R');
        bone_targets.push_back(sided ? json(std::string(1, name[0] == 'L' ? 'R' : 'L') + name.substr(1)) : target);
      } else {
        const Eigen::Vector3d end = mirrored(vector3(JsonField(target, entry.source(), entry.path() + ".bone_to")));
        bone_targets.push_back(json::array({end.x(), end.y(), end.z()}));
      }
      recipe.joints.push_back(joint);
      continue;
    }
    const JsonField parent = entry["parent"];
    if (j == 0 && !parent.value().is_null()) throw parent.error("the first joint is the root: expected null");
    if (j > 0) {
      const int p = parent.value().is_string() ? recipe.joint_index(parent.text()) : -1;
      if (p < 0) throw parent.error("expected the name of an earlier joint");
      joint.parent = p;
    }
    joint.position = vector3(entry["position"]);
    if (entry.has("skin_reach")) {
      joint.skin_reach = entry["skin_reach"].number();
      if (!(joint.skin_reach > 0.0)) throw entry["skin_reach"].error("expected a positive distance (metres)");
    }
    recipe.joints.push_back(joint);
    bone_targets.push_back(entry["bone_to"].value());
  }
  for (size_t j = 0; j < recipe.joints.size(); ++j) {
    const JsonField target(bone_targets[j], joints.source(), entries[j].path() + ".bone_to");
    if (target.value().is_string()) {
      const int to = recipe.joint_index(target.text());
      if (to < 0) throw target.error("unknown joint '" + target.text() + "'");
      recipe.joints[j].bone_end = recipe.joints[to].position;
    } else {
      recipe.joints[j].bone_end = vector3(target);
    }
    if ((recipe.joints[j].bone_end - recipe.joints[j].position).norm() < 1e-3)
      throw target.error("the bone of '" + recipe.joints[j].name + "' has zero length");
  }
}

Eigen::Vector3d point_or_joint(const JsonField& value, const HorseRecipe& recipe) {
  if (value.value().is_string()) {
    const int j = recipe.joint_index(value.text());
    if (j < 0) throw value.error("unknown joint '" + value.text() + "'");
    return recipe.joints[j].position;
  }
  return vector3(value);
}

SkinPrimitive parse_primitive(const JsonField& entry, const HorseRecipe& recipe, bool mirror) {
  entry.expect_keys({"name", "blend", "operation", "mirror", "center", "radii", "from", "to", "sections", "caps"});
  SkinPrimitive primitive;
  primitive.name = entry["name"].text();
  primitive.blend = number_or(entry, "blend", 0.0);
  if (primitive.blend < 0.0) throw entry["blend"].error("expected >= 0");
  primitive.operation =
      entry.has("operation")
          ? entry["operation"].name_of<PrimitiveOperation>(
                {{"union", PrimitiveOperation::kUnion}, {"subtract", PrimitiveOperation::kSubtract}}, "operation")
          : PrimitiveOperation::kUnion;
  // A mirrored copy reads its joint references from the other side, then reflects explicit points.
  auto locate = [&](const char* field) {
    const JsonField value = entry[field];
    if (mirror && value.value().is_string()) {
      const json other_side(mirror_joint_name(value.text(), recipe));
      return point_or_joint(JsonField(other_side, value.source(), value.path()), recipe);
    }
    const Eigen::Vector3d point = point_or_joint(value, recipe);
    return mirror && !value.value().is_string() ? mirrored(point) : point;
  };
  if (entry.has("center")) {
    primitive.is_ellipsoid = true;
    primitive.from = locate("center");
    primitive.radii = vector3(entry["radii"]);
    if (primitive.radii.minCoeff() <= 0.0) throw entry["radii"].error("expected positive radii");
  } else {
    primitive.from = locate("from");
    primitive.to = locate("to");
    if ((primitive.to - primitive.from).norm() < 1e-4) throw entry.error("segment has zero length");
    const JsonField sections = entry["sections"];
    if (!sections.value().is_array() || sections.value().empty())
      throw sections.error("expected [[t, r_sagittal, r_lateral], ...]");
    for (const JsonField& item : sections.elements()) {
      const Eigen::Vector3d section = vector3(item);
      if (section.y() <= 0.0 || section.z() <= 0.0 || section.x() < 0.0 || section.x() > 1.0 ||
          (!primitive.sections.empty() && section.x() <= primitive.sections.back().x()))
        throw item.error("expected increasing t in [0, 1] and positive radii");
      primitive.sections.push_back(section);
    }
    if (entry.has("caps")) {
      const JsonField caps = entry["caps"];
      const double cap_start = caps[0].number(), cap_end = caps[1].number();
      if (cap_start <= 0.0 || cap_end <= 0.0) throw caps.error("expected two positive radii");
      primitive.cap_start = cap_start;
      primitive.cap_end = cap_end;
    }
  }
  if (mirror) primitive.name = mirror_primitive_name(primitive.name);
  return primitive;
}

void parse_surface(const JsonField& surface, HorseRecipe& recipe) {
  surface.expect_keys({"ground_blend", "primitives"});
  recipe.ground_blend = number_or(surface, "ground_blend", recipe.ground_blend);
  const JsonField primitives = surface["primitives"];
  if (!primitives.value().is_array() || primitives.value().empty())
    throw primitives.error("expected a non-empty array");
  for (const JsonField& primitive : primitives.elements()) {
    recipe.primitives.push_back(parse_primitive(primitive, recipe, false));
    if (primitive.has("mirror") && primitive["mirror"].boolean())
      recipe.primitives.push_back(parse_primitive(primitive, recipe, true));
  }
}

void parse_settings(const JsonField& root, HorseRecipe& recipe) {
  if (root.has("mesh")) {
    const JsonField mesh = root["mesh"];
    mesh.expect_keys({"mesher_angle_deg", "mesher_radius", "mesher_distance", "low_res_vertices", "remesh_iterations",
                      "projection_iterations"});
    RecipeMeshSettings& m = recipe.mesh;
    m.mesher_angle_deg = number_or(mesh, "mesher_angle_deg", m.mesher_angle_deg);
    m.mesher_radius = number_or(mesh, "mesher_radius", m.mesher_radius);
    m.mesher_distance = number_or(mesh, "mesher_distance", m.mesher_distance);
    m.low_res_vertices = static_cast<int>(number_or(mesh, "low_res_vertices", m.low_res_vertices));
    m.remesh_iterations = static_cast<int>(number_or(mesh, "remesh_iterations", m.remesh_iterations));
    m.projection_iterations = static_cast<int>(number_or(mesh, "projection_iterations", m.projection_iterations));
    if (m.mesher_radius <= 0 || m.mesher_distance <= 0 || m.low_res_vertices < 100 || m.remesh_iterations < 0 ||
        m.projection_iterations < 0 || m.mesher_angle_deg <= 0 || m.mesher_angle_deg > 35)
      throw mesh.error("expected positive sizes, low_res_vertices >= 100 and mesher_angle_deg in (0, 35]");
  }
  if (root.has("skinning")) {
    const JsonField skinning = root["skinning"];
    skinning.expect_keys({"max_influences", "heat_constant"});
    RecipeSkinningSettings& s = recipe.skinning;
    s.max_influences = static_cast<int>(number_or(skinning, "max_influences", s.max_influences));
    s.heat_constant = number_or(skinning, "heat_constant", s.heat_constant);
    if (s.max_influences < 1 || s.heat_constant <= 0)
      throw skinning.error("expected max_influences >= 1 and heat_constant > 0");
  }
  if (root.has("regressor")) {
    const JsonField regressor = root["regressor"];
    regressor.expect_keys({"slab_half_width", "max_radius", "max_error"});
    RecipeRegressorSettings& r = recipe.regressor;
    r.slab_half_width = number_or(regressor, "slab_half_width", r.slab_half_width);
    r.max_radius = number_or(regressor, "max_radius", r.max_radius);
    r.max_error = number_or(regressor, "max_error", r.max_error);
    if (r.slab_half_width <= 0 || r.max_radius <= 0 || r.max_error <= 0)
      throw regressor.error("expected positive values");
  }
  if (root.has("targets")) {
    const JsonField targets = root["targets"];
    targets.expect_keys({"withers_height", "body_length", "tolerance"});
    recipe.target_withers_height = number_or(targets, "withers_height", recipe.target_withers_height);
    recipe.target_body_length = number_or(targets, "body_length", recipe.target_body_length);
    recipe.target_tolerance = number_or(targets, "tolerance", recipe.target_tolerance);
  }
}

void parse_landmarks(const JsonField& landmarks, HorseRecipe& recipe) {
  if (!landmarks.value().is_object()) throw landmarks.error("expected an object of name -> rule");
  for (const auto& [name, rule] : landmarks.members()) {
    rule.expect_keys({"part", "extreme", "near"});
    RecipeLandmark landmark;
    landmark.name = name;
    if (rule.has("part")) {
      landmark.part = rule["part"].value().is_string() ? rule["part"].text() : "";
      if (recipe.joint_index(landmark.part) < 0) throw rule["part"].error("expected a joint (part) name");
    }
    if (rule.has("extreme")) {
      landmark.use_extreme = true;
      landmark.point = vector3(rule["extreme"]);
      if (landmark.point.norm() < 1e-9) throw rule["extreme"].error("expected a non-zero direction");
      landmark.point.normalize();
    } else if (rule.has("near")) {
      landmark.point = vector3(rule["near"]);
    } else {
      throw rule.error("expected \"near\": [x, y, z] or \"extreme\": [dx, dy, dz]");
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
  const JsonField root(recipe_json, source);
  // "frame" documents the file for its readers. The builder works in its one frame and in metres,
  // so "units" and "version" are checked: a recipe in millimetres would build a horse 1000 times
  // too large without a word.
  root.expect_keys({"name", "version", "units", "frame", "skeleton", "surface", "mesh", "skinning", "regressor",
                    "targets", "landmarks", "shape_variation", "muscles", "fixed_vertices"});
  if (root.has("units") && root["units"].text() != "m")
    throw root["units"].error("expected \"m\" (recipes are in metres), got \"" + root["units"].text() + "\"");
  if (root.has("version") && root["version"].integer() != 1)
    throw root["version"].error("expected recipe version 1, got " + root["version"].value().dump());
  HorseRecipe recipe;
  recipe.name = root.has("name") ? root["name"].text() : std::string("horse-default");
  parse_joints(root["skeleton"], recipe);
  parse_surface(root["surface"], recipe);
  parse_settings(root, recipe);
  parse_landmarks(root["landmarks"], recipe);
  return recipe;
}

}  // namespace varen::tools
