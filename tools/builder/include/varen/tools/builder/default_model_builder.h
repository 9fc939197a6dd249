#pragma once
// The default horse model from its recipe (share/models/horse-default/recipe.json): the rig
// (horse_rig.h: mesh at two resolutions, skeleton, skinning weights, parts, joint regressor,
// landmarks), then the shape space, the muscles and the fixed vertices where the recipe has
// "shape_variation", "muscles" and "fixed_vertices" (horse_fixed_vertices.h), then
// BodyModel::validate. `varen model build` and tools/scripts/build-default-model.sh call it.

#include <nlohmann/json.hpp>
#include <string>

#include "varen/model/body_model.h"
#include "varen/tools/builder/horse_muscles.h"
#include "varen/tools/builder/horse_rig.h"
#include "varen/tools/builder/horse_shape.h"

namespace varen::tools {

struct DefaultModelReport {
  HorseRigReport rig;
  HorseShapeReport shape;      // Empty when the recipe has no "shape_variation".
  HorseMusclesReport muscles;  // Empty when the recipe has no "muscles".
  double seconds_total = 0.0;
};

// Deterministic: the same recipe gives the same model (and the same .npz bytes). `source` names
// the recipe in errors. Throws varen::Error naming the recipe key or the failing step.
model::BodyModel build_default_model(const nlohmann::json& recipe, DefaultModelReport* report = nullptr,
                                     const std::string& source = "recipe");

// The steps after the rig: shape space, muscles and fixed vertices (where the recipe has their
// keys), then validation. build_default_model == build_horse_rig followed by this.
void complete_default_model(model::BodyModel& rig, const nlohmann::json& recipe, DefaultModelReport* report = nullptr,
                            const std::string& source = "recipe");

// Reads the recipe JSON from `path`; throws varen::Error naming the file when it is missing or not JSON.
nlohmann::json read_recipe(const std::string& path);

}  // namespace varen::tools
