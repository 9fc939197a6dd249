#pragma once
// The default horse's shape space (paper section 3.1): prototypes (horse_prototypes.h) -> PCA
// (varen/model/shape_space.h) -> the paper's limb-scaling directions (limb_scaling.h).
//
// Recipe keys, under "shape_variation" (besides those horse_prototypes.h reads):
//   pca_components  number of PCA betas kept (they come first; betas 0 and 1 are oriented so
//                   that +1 is a larger and a heavier horse)
//   limb_scaling    [{name, joints: [...], scale, axes: [x, y, z]}], appended after the PCA betas
//                   in order (paper: ears together 0.05 on all axes; each leg and the tail 0.1
//                   on the vertical axis)

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

// What the shape-space build measured, for the CLI report and the tests.
struct HorseShapeReport {
  int num_prototypes = 0;
  double min_withers_height = 0.0;  // Over the prototypes (metres).
  double max_withers_height = 0.0;
  std::vector<double> explained_variance_ratio;  // Of the kept PCA components.
  // Correlation over the prototypes of beta 0 with their size and of beta 1 with their build.
  double size_correlation = 0.0;
  double build_correlation = 0.0;
  // Largest distance between the joints the regressor gives on a prototype and the prototype's
  // own deformed skeleton (metres): how well regressed joints follow the shapes.
  double max_joint_regression_error = 0.0;
  std::vector<std::string> beta_names;  // "pca0", ..., then the limb-scaling names.
};

// Replaces rig.v_template by the prototypes' mean and rig.shapedirs by the PCA components
// followed by the limb-scaling directions (computed on the new template). Everything else is
// kept. `source` names the recipe in errors. Throws varen::Error naming the key for a missing or
// malformed field, and when PCA yields fewer components than pca_components.
void add_horse_shape_space(model::BodyModel& rig, const nlohmann::json& recipe, HorseShapeReport* report = nullptr,
                           const std::string& source = "recipe");

}  // namespace varen::tools
