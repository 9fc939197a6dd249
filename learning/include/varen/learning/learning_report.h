#pragma once
// The JSON reports of `varen learn shape` and `varen learn deformations` (FORMATS.md "Learned
// models"). Lengths are in millimetres.

#include <nlohmann/json.hpp>
#include <string>

#include "varen/learning/deformation_learning.h"
#include "varen/learning/shape_learning.h"

namespace varen::learning {

// {"kind": "shape", "run", "model_out", "prototypes": [horse], "held_out_horses", "beta_names",
//  "pca_components", "explained_variance_ratio": [K], "cumulative_explained_variance": [K],
//  "standard_deviations_mm": [K], "leave_one_out": [{"horse", "pca_components", "mean_mm", "max_mm"}],
//  "leave_one_out_mean_mm" (null when fewer than three prototypes)}
nlohmann::json shape_learning_json(const ShapeLearningResult& result, const std::vector<RestPrototype>& prototypes,
                                   const HoldoutOptions& holdout, const std::string& run, const std::string& model_out);

// {"kind", "run", "model_out", "training_frames", "training_rms_mm", "training_target_rms_mm",
//  "boundary_vertices", "groups", "holdout": {"every_kth_frame", "horses"},
//  "in_shape": GROUP, "out_shape": GROUP, "held_out": [{"horse", "sequence", "frame", "set":
//  "in_shape"|"out_shape", "target_rms_mm", "residual_rms_mm"}], "seconds"}
// GROUP = {"frames", "target_rms_mm", "residual_rms_mm"} (means over the frames; null when none).
nlohmann::json deformation_learning_json(const DeformationLearningResult& result,
                                         const DeformationLearningOptions& options, const std::string& run,
                                         const std::string& model_out, double seconds);

}  // namespace varen::learning
