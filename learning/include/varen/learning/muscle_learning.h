#pragma once
// VAREN's muscle deformer (paper Eq. 3-5; body_model.h MuscleDeformer) learned from rest-pose
// offset targets (training_set.h) by linear least squares.
//
// The selection A is fixed at the paper's initialisation: muscle i reads the quaternion features
// of the joints of the parts its vertices lie in, of their parents and of their children (the
// root has no feature), and betas 0 and 1. With A fixed, M_i = A_i o W_m,i scales decoder
// columns, so the scales fold into the decoders: W_m is written as 1 on A's support and the
// problem stays linear in the decoders D_i. The objective, per training frame t (1/N sum_t):
//   sum_i |y_t[I_i] - D_i (A_i o b_t)|^2                        data (rest-pose offsets, metres)
//   + ridge |D|^2                                                 every decoder entry
//   + penalised_part_weight |D[:, features of penalised parts]|^2 the paper's sparsity term on A for
//                                                                 tail, feet, mouth and ears, as a
//                                                                 ridge on those columns (not L1)
//   + boundary_edge_weight sum_(a,b) |dv_a,t - dv_b,t|^2         edge lengths of dv over the edges
//                                                                 of the triangles whose corners lie
//                                                                 in different muscles (or none)
// Without the boundary term every muscle is an independent dense ridge regression (one
// Cholesky factorisation of its selected Gram matrix); with it, the rows of the boundary vertices
// are coupled, and block Gauss-Seidel sweeps over those vertices (each an exact solve of its 3 x s
// rows, the others fixed) minimise the whole convex objective.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/learning/deformation_statistics.h"
#include "varen/model/body_model.h"

namespace varen::learning {

struct MuscleLearningOptions {
  // Ridge on every decoder entry, relative to the per-frame data term. Resolves the near-collinear
  // quaternion w features (all close to 1 for small rotations); small enough not to bias the fit.
  double ridge = 1e-6;
  // Weight of the squared dv edge lengths on muscle-boundary triangles relative to one vertex's
  // data term: the paper's alpha_bound / alpha_dist = 0.1. 0 solves every muscle independently.
  double boundary_edge_weight = 0.1;
  // Gauss-Seidel sweeps over the boundary vertices (when boundary_edge_weight > 0).
  int boundary_iterations = 20;
  // Parts (joint names) whose quaternion features are penalised, and the extra ridge on their
  // decoder columns (relative to the data term).
  std::vector<std::string> penalised_parts;
  double penalised_part_weight = 1e-3;
};

struct MuscleLearningResult {
  model::MuscleDeformer deformer;  // In the toolkit's format; A and W_m M x P, decoders (3 n_i) x P.
  // Root mean square over vertices and frames of the per-vertex residual length (mm) of the
  // training targets, with the learned deformer and without any (the targets' own size).
  double training_rms_mm = 0.0;
  double training_target_rms_mm = 0.0;
  int boundary_vertices = 0;  // Vertices on the coupled boundary edges.
};

// I_i of every muscle: the model's own deformer's vertex lists when it has one (its decoder row
// order), else the vertices of each muscle_labels value 0..max, ascending. Throws varen::Error when
// the model has neither.
std::vector<std::vector<int>> muscle_vertex_lists(const model::BodyModel& model);

// The paper's initial selection (above): M x P, 1 on each muscle's selected features, else 0.
Eigen::MatrixXd initial_muscle_selection(const model::BodyModel& model,
                                         const std::vector<std::vector<int>>& vertex_lists);

// Learns the decoders from `statistics` (muscle_features of the frames, rest-pose offsets 3V).
// Throws varen::Error when the statistics' sizes are not the model's, a penalised part is not a
// joint of the model, or a weight is negative.
MuscleLearningResult learn_muscle_deformer(const model::BodyModel& model, const DeformationStatistics& statistics,
                                           const MuscleLearningOptions& options);

// The decoders of any disjoint vertex groups `lists` (the I_i) with a fixed 0/1 feature selection
// (M x P), by the objective above: what learn_muscle_deformer and the STAR learner
// (star_learning.h) solve. The deformer's A and W_m are `selection`. Throws as
// learn_muscle_deformer, and when `selection` is not lists.size() x P.
MuscleLearningResult fit_selected_decoders(const model::BodyModel& model, const DeformationStatistics& statistics,
                                           const std::vector<std::vector<int>>& lists, const Eigen::MatrixXd& selection,
                                           const MuscleLearningOptions& options);

}  // namespace varen::learning
