#pragma once
// Linear-blend-skinning weights by bone heat (Baran and Popovic, "Automatic rigging and
// animation of 3D characters", 2007): for each bone j solve the diffusion
//   (L + M H) w_j = M H p_j
// on the mesh, where L is the cotangent Laplacian, M the lumped (barycentric) vertex areas,
// H_ii = c / d_i^2 with d_i the distance from vertex i to the nearest bone it can see (the
// segment to the bone stays inside the surface) among the bones that reach it (BoneSegment::reach),
// and p_j(i) = 1 when that bone is j; a bone's weights then fade out beyond its reach.
// One sparse Cholesky factorisation serves every bone.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct BoneSegment {
  Eigen::Vector3d from;  // Joint position (metres).
  Eigen::Vector3d to;    // Distal end of the bone (metres).
  // Farthest a vertex may be from this bone and still take it as its nearest bone (metres); the
  // bone's weights fade linearly to zero between `reach` and twice it. A short bone beside a larger
  // mass (an ear beside the crest of the neck) otherwise moves skin whose own bone runs deeper
  // inside it. A vertex that no bone reaches takes the nearest one.
  double reach = std::numeric_limits<double>::infinity();
};

struct BoneHeatOptions {
  // Non-zeros kept per vertex (the largest weights, renormalised); 4 is the usual LBS budget.
  int max_influences = 4;
  // c in H_ii = c / d_i^2. Larger keeps weights closer to the nearest-bone assignment (sharper).
  double heat_constant = 1.0;
};

// `vertices` V x 3 and `faces` F x 3 of a closed manifold mesh; one bone per joint.
// Returns V x J weights: non-negative, at most max_influences non-zeros per row, rows summing to one.
model::SparseRowMatrix bone_heat_weights(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                         const std::vector<BoneSegment>& bones, const BoneHeatOptions& options = {});

}  // namespace varen::tools
