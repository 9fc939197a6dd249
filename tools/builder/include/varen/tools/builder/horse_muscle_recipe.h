#pragma once
// The "muscles" object of the default horse's recipe (share/models/horse-default/recipe.json),
// parsed into plain values; horse_muscles.h says what each one does to the model. Joint names are
// kept as written: they are checked against the rig when the muscles are built.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace varen::tools {

// A point where a muscle region starts growing: the skin hit by a ray from a point of a bone.
struct MuscleSeedRecipe {
  std::string joint;          // The bone's joint; for a paired region, the left side's.
  double along = 0.5;         // Fraction of the way from the joint to its main child.
  Eigen::Vector3d direction;  // (forward, up, lateral towards the muscle's side); non-zero, not normalised.
};

struct MuscleRegionRecipe {
  std::string name;
  bool paired = false;                  // Defined for the left side and mirrored: "<name>_left" and "<name>_right".
  std::vector<MuscleSeedRecipe> seeds;  // At least one.
  std::vector<std::string> parts;       // Extra joint parts the region may claim besides its seeds'.
};

struct HorseMuscleRecipe {
  std::vector<std::string> parts;           // The muscle parts (joint names).
  double amplitude_at_45_degrees = 0.0;     // Metres.
  double falloff_width = 0.0;               // Metres of geodesic distance; > 0.
  double influence_radius = 0.0;            // Metres; > 0.
  int falloff_smoothing_iterations = 0;     // >= 0.
  double max_total_influence = 0.0;         // > 0.
  std::vector<MuscleRegionRecipe> regions;  // In muscle order (a paired region gives two muscles).
};

// Parses `muscles`, the value of the recipe's "muscles" key. `source` names the recipe in errors.
// Throws varen::Error naming the key (e.g. "muscles.regions[3].seeds[0][2]") for an unknown key or
// a missing, mistyped or out-of-range field.
HorseMuscleRecipe parse_horse_muscle_recipe(const nlohmann::json& muscles, const std::string& source = "recipe");

}  // namespace varen::tools
