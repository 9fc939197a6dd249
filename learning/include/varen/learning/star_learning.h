#pragma once
// STAR's pose-dependent deformations (paper section 4, "STAR Pose-dependent Deformations") learned
// from rest-pose offset targets (training_set.h), written in the muscle deformer's format so every
// command poses them (body_model.h MuscleDeformer, features b of muscle_features).
//
// STAR sums per-joint linear models, each over the quaternions of joint j and of its neighbours
// (parent and children) and betas 0..1, weighted per vertex by rectified activations
// a_vj = max(0, 1 - |v - J_j| / activation_radius) initialised from the distance between the rest
// vertex and joint j (the root has no model; a vertex beyond every radius keeps its nearest
// joint). In a least-squares fit each joint's model has free rows per vertex, so a positive
// activation's value is absorbed by those rows and only its support matters: a vertex reads the
// features of every joint active on it. The activations are kept at their initialisation, not
// learned. Vertices reading the same features form one group, a "muscle" of the archive, whose
// decoders fit_selected_decoders (muscle_learning.h) solves, with its ridge and group-boundary
// edge term.

#include <Eigen/Core>
#include <vector>

#include "varen/learning/deformation_statistics.h"
#include "varen/learning/muscle_learning.h"
#include "varen/model/body_model.h"

namespace varen::learning {

struct StarLearningOptions {
  // Metres: a joint acts on the rest vertices within this distance (the default horse's joints
  // lie 0.1-0.4 m apart, so most vertices read two to four joints and their neighbours).
  double activation_radius = 0.3;
  // Ridge and boundary edge term of the decoders (penalised_parts included).
  MuscleLearningOptions fit;
};

// The groups of vertices that read the same features, and their M x P 0/1 selection, for
// `model`'s rest template and regressed joints. Every vertex is in one group. Throws varen::Error
// when the radius is not positive or the model has a single joint.
struct StarGroups {
  std::vector<std::vector<int>> vertex_lists;
  Eigen::MatrixXd selection;
};
StarGroups star_vertex_groups(const model::BodyModel& model, double activation_radius);

// star_vertex_groups then fit_selected_decoders.
MuscleLearningResult learn_star_deformer(const model::BodyModel& model, const DeformationStatistics& statistics,
                                         const StarLearningOptions& options);

}  // namespace varen::learning
