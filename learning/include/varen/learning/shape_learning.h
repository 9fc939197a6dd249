#pragma once
// The shape space of a model learned from rest-pose prototypes (paper section 3.1, Eq. 2): the
// mean template, the principal components of the prototypes (model/shape_space.h: unit-variance
// betas), and the paper's limb-scaling directions (tools/builder/limb_scaling.h) computed on the
// mean, appended after the PCA betas. Everything else of the model (faces, regressor, skinning
// weights, parts, landmarks, correctives) is kept: the regressor then regresses the joints of the
// learned shapes. The correctives' betas 0..1 features read the learned betas from then on.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/learning/training_set.h"
#include "varen/model/body_model.h"
#include "varen/model/shape_space.h"
#include "varen/tools/builder/limb_scaling.h"

namespace varen::learning {

struct ShapeLearningOptions {
  // PCA betas kept. 0 keeps every component the prototypes span (at most N - 1 for N prototypes);
  // a larger request is clipped to that.
  int pca_components = 0;
  // Limb-scaling directions appended after the PCA betas, in order.
  std::vector<tools::LimbScaling> limb_scaling;
};

// How well a shape space learned without one prototype reaches it.
struct LeaveOneOutError {
  std::string horse;
  int pca_components = 0;  // Of the space learned from the others (at most N - 2).
  double mean_mm = 0.0;    // Mean per-vertex distance of the least-squares reconstruction (mm).
  double max_mm = 0.0;     // Largest per-vertex distance (mm).
};

struct ShapeLearningResult {
  model::BodyModel model;               // The input model with v_template and shapedirs learned.
  model::ShapeSpace space;              // The PCA of all prototypes.
  std::vector<std::string> beta_names;  // "pca0", ..., then the limb names.
  // Per prototype, in input order; empty for fewer than three prototypes (the others must span a
  // space of at least one component).
  std::vector<LeaveOneOutError> leave_one_out;
};

// Learns the shape space of `prototypes` (rest-pose shapes of `base`'s topology). Throws
// varen::Error for fewer than two prototypes, a prototype whose vertex count is not the model's,
// or a limb naming an unknown joint.
ShapeLearningResult learn_shape_space(const model::BodyModel& base, const std::vector<RestPrototype>& prototypes,
                                      const ShapeLearningOptions& options);

// The options of share/configs/learn_shape.json ({"description", "pca_components" (>= 0),
// "limb_scaling": [{name, joints, scale, axes}]}). Throws varen::Error naming the file and key.
ShapeLearningOptions read_shape_learning_config(const std::string& path);

// share/configs/learn_shape.json of the source tree.
std::string default_shape_learning_config_path();

}  // namespace varen::learning
