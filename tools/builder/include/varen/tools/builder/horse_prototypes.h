#pragma once
// Synthetic prototype horses for the default model's shape space: deterministic variations of
// the rig's template, from pony to draft and from fine to heavy build, in correspondence with it.
//
// Recipe: the object under "shape_variation" of share/models/horse-default/recipe.json:
//   seed              integer seed of the generator (a 32-bit Mersenne twister; same seed, same horses)
//   height_landmark   landmark whose height above the floor is the withers height (e.g. "withers")
//   standing_legs     joints heading the legs that stand on the floor (e.g. "LFLeg1"): after scaling,
//                     each leg is moved vertically, blended by its skinning weights, so its lowest
//                     vertex is back on the template's floor
//   breeds            [{name, count, withers_height: [min, max] metres, build: [min, max]}]: each
//                     breed adds `count` horses with uniform height and build in those ranges
//   build_effects     {joint: [along, depth, width]}: relative change of the part's bone-frame scales
//                     (bone_scaling.h) at build +1 (heavy); build -1 gives the opposite (fine)
//   factors           [{name, effects: {joint: [along, depth, width]}}]: independent proportions
//                     (neck length, head size, ...), each uniform in [-1, 1] per horse
// A joint key without its side letter applies to both sides ("FLeg1": LFLeg1 and RFLeg1).
// Factor values (build and the independent ones) are centred over the prototypes and heights are
// scaled so their mean is the template's, so the prototypes' mean stays close to the template.
// Horse n is: scale_bones with 1 + sum(value * effect) per part, the standing correction, then a
// uniform scaling by height_n / mean height about the point on the floor below the root joint.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct HorsePrototypes {
  std::vector<Eigen::MatrixX3d> vertices;  // N x (V x 3) prototype shapes (metres), in correspondence with the rig.
  std::vector<Eigen::MatrixX3d> joints;    // N x (J x 3) their skeletons, moved with the parts.
  std::vector<std::string> breeds;         // N breed names.
  // N x F factor values: column 0 "size" (relative scale), column 1 "build", then the recipe's
  // factors in order; names in factor_names.
  Eigen::MatrixXd factors;
  std::vector<std::string> factor_names;
  Eigen::VectorXd withers_heights;  // N heights of the height landmark above the floor (metres).
};

// Generates the prototypes of `shape_variation` (the recipe object described above) from `rig`
// (template, joint regressor, skinning weights, parents, joint names, landmarks). `source` names
// the recipe file in errors. Throws varen::Error naming the key for a missing or malformed field,
// an unknown joint or landmark, an empty breed list, or fewer than two horses.
HorsePrototypes generate_horse_prototypes(const model::BodyModel& rig, const nlohmann::json& shape_variation,
                                          const std::string& source = "recipe");

}  // namespace varen::tools
