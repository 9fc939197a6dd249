#include "varen/tools/builder/horse_muscle_recipe.h"

#include "varen/model/io/json_config.h"

namespace varen::tools {
namespace {

using model::JsonField;

MuscleSeedRecipe parse_seed(const JsonField& seed) {
  if (!seed.value().is_array() || seed.value().size() != 3)
    throw seed.error("expected [joint, fraction along the bone, [forward, up, lateral]]");
  MuscleSeedRecipe out;
  out.joint = seed[0].text();
  out.along = seed[1].number();
  out.direction = seed[2].numbers(3);
  if (!(out.direction.norm() > 0.0)) throw seed[2].error("direction must be non-zero");
  return out;
}

MuscleRegionRecipe parse_region(const JsonField& region) {
  region.expect_keys({"name", "paired", "seeds", "parts"});
  MuscleRegionRecipe out;
  out.name = region["name"].text();
  if (region.has("paired")) out.paired = region["paired"].boolean();
  if (region.has("parts")) out.parts = region["parts"].texts();
  const std::vector<JsonField> seeds = region["seeds"].elements();
  if (seeds.empty()) throw region["seeds"].error("expected at least one seed");
  for (const JsonField& seed : seeds) out.seeds.push_back(parse_seed(seed));
  return out;
}

}  // namespace

HorseMuscleRecipe parse_horse_muscle_recipe(const nlohmann::json& muscles, const std::string& source) {
  const JsonField spec(muscles, source, "muscles");
  spec.expect_keys({"parts", "amplitude_at_45_degrees", "falloff_width", "influence_radius",
                    "falloff_smoothing_iterations", "max_total_influence", "regions"});
  HorseMuscleRecipe recipe;
  recipe.amplitude_at_45_degrees = spec["amplitude_at_45_degrees"].number();
  recipe.falloff_width = spec["falloff_width"].number();
  recipe.influence_radius = spec["influence_radius"].number();
  recipe.max_total_influence = spec["max_total_influence"].number();
  recipe.falloff_smoothing_iterations = spec["falloff_smoothing_iterations"].integer();
  if (recipe.falloff_smoothing_iterations < 0) throw spec["falloff_smoothing_iterations"].error("expected >= 0");
  if (!(recipe.max_total_influence > 0.0)) throw spec["max_total_influence"].error("expected a positive number");
  if (!(recipe.falloff_width > 0.0)) throw spec["falloff_width"].error("expected a positive length (metres)");
  if (!(recipe.influence_radius > 0.0)) throw spec["influence_radius"].error("expected a positive length (metres)");
  recipe.parts = spec["parts"].texts();
  for (const JsonField& region : spec["regions"].elements()) recipe.regions.push_back(parse_region(region));
  return recipe;
}

}  // namespace varen::tools
