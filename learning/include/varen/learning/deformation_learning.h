#pragma once
// `varen learn deformations` as one pipeline step: the tracked frames of a `varen register` run
// (training_set.h) -> their rest-pose offsets and features -> the least-squares statistics
// (deformation_statistics.h) of the training frames -> the learned deformer (muscle_learning.h,
// pose_blend_shape_learning.h or star_learning.h) in a copy of the run's model -> its error on the
// held-out frames.

#include <string>
#include <vector>

#include "varen/learning/muscle_learning.h"
#include "varen/learning/pose_blend_shape_learning.h"
#include "varen/learning/star_learning.h"
#include "varen/learning/training_set.h"
#include "varen/model/body_model.h"
#include "varen/tools/batch/run_outputs.h"

namespace varen::learning {

enum class DeformerKind {
  Muscles,          // VAREN's muscle deformer (Eq. 3-5).
  PoseBlendShapes,  // SMPL's posedirs.
  Star,             // STAR's per-joint models, in the muscle deformer's format.
};

// "muscles" / "pose-blend-shapes" / "star".
std::string deformer_kind_name(DeformerKind kind);
// The inverse of deformer_kind_name; throws varen::Error listing the known kinds.
DeformerKind parse_deformer_kind(const std::string& name);

struct DeformationLearningOptions {
  DeformerKind kind = DeformerKind::Muscles;
  MuscleLearningOptions muscles;
  PoseBlendShapeLearningOptions pose_blend_shapes;
  StarLearningOptions star;
  HoldoutOptions holdout;
};

// A held-out frame's rest-pose offsets against the learned deformer's, both as the toolkit
// evaluates them (the learned model posed by the frame's params and carried back to rest).
struct HeldOutFrameError {
  std::string horse, sequence, frame;
  FrameRole role = FrameRole::HeldOutFrame;
  double target_rms_mm = 0.0;    // RMS per-vertex length of the target offsets: the error without a deformer.
  double residual_rms_mm = 0.0;  // RMS per-vertex length of target - learned offsets.
};

struct DeformationLearningResult {
  // The run's model with the learned deformer: muscles or STAR's groups as its muscle deformer
  // (posedirs cleared), or posedirs (muscles cleared), so PoseCorrectives::Auto poses with it in
  // every command.
  model::BodyModel model;
  int training_frames = 0;
  double training_rms_mm = 0.0;         // Residual on the training frames (learners' definition).
  double training_target_rms_mm = 0.0;  // The training targets' own RMS.
  int boundary_vertices = 0;            // Muscles and STAR: vertices of the boundary edge term.
  int groups = 0;                       // Muscles and STAR: vertex groups (muscles) of the deformer.
  std::vector<HeldOutFrameError> held_out;
};

// Throws varen::Error naming the run folder when it has no training frame, and naming the file
// when a frame's params or mesh do not fit `run_model` (the model the run registered with).
DeformationLearningResult learn_deformations(const tools::BatchOutputs& outputs, const model::BodyModel& run_model,
                                             const DeformationLearningOptions& options);

// The learners' options of share/configs/learn_deformations.json: {"description", "muscles":
// {"ridge", "boundary_edge_weight", "boundary_iterations", "penalised_parts", "penalised_part_weight"},
// "pose_blend_shapes": {"ridge"}, "star": {"activation_radius", "ridge", "boundary_edge_weight",
// "boundary_iterations"}}, every key optional. Sets `options`' learner fields, keeps the
// others. Throws varen::Error naming the file and key.
void read_deformation_learning_config(const std::string& path, DeformationLearningOptions& options);

// share/configs/learn_deformations.json of the source tree.
std::string default_deformation_learning_config_path();

}  // namespace varen::learning
