#include "varen/model/joint_dependencies.h"

#include <algorithm>

namespace varen::model {
namespace {

// Joints whose features the muscle deformer reads, per muscle: A o W_m is nonzero on one of the
// joint's four quaternion features (features 4 (k - 1) .. 4 (k - 1) + 3 belong to joint k >= 1).
std::vector<std::vector<int>> muscle_joints(const MuscleDeformer& muscles, int num_joints) {
  std::vector<std::vector<int>> joints(static_cast<size_t>(muscles.num_muscles()));
  for (int i = 0; i < muscles.num_muscles(); ++i)
    for (int k = 1; k < num_joints; ++k)
      for (int f = 4 * (k - 1); f < 4 * k; ++f)
        if (muscles.A(i, f) * muscles.W_m(i, f) != 0.0) {
          joints[static_cast<size_t>(i)].push_back(k);
          break;
        }
  return joints;
}

// Joints k whose nine pose-feature columns of posedirs are nonzero in one of vertex v's three rows.
void add_blend_shape_joints(const BodyModel& model, int v, std::vector<char>& uses) {
  const int J = model.num_joints();
  for (int k = 1; k < J; ++k) {
    if (uses[static_cast<size_t>(k)]) continue;
    const auto block = model.posedirs.block(3 * v, 9 * (k - 1), 3, 9);
    if ((block.array() != 0.0).any()) uses[static_cast<size_t>(k)] = 1;
  }
}

}  // namespace

std::vector<std::vector<int>> vertex_joint_dependencies(const BodyModel& model, PoseCorrectives correctives) {
  const PoseCorrectives resolved = resolve_correctives(model, correctives);
  const int V = model.num_vertices(), J = model.num_joints();
  std::vector<std::vector<int>> of_muscle;
  std::vector<int> muscle_of(static_cast<size_t>(V), -1);
  if (resolved == PoseCorrectives::Muscles) {
    of_muscle = muscle_joints(*model.muscles, J);
    for (int i = 0; i < model.muscles->num_muscles(); ++i)
      for (int v : model.muscles->vertex_lists[static_cast<size_t>(i)]) muscle_of[static_cast<size_t>(v)] = i;
  }
  std::vector<std::vector<int>> dependencies(static_cast<size_t>(V));
  std::vector<char> uses(static_cast<size_t>(J));
  for (int v = 0; v < V; ++v) {
    std::fill(uses.begin(), uses.end(), 0);
    uses[0] = 1;
    for (SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it)
      if (it.value() != 0.0)
        for (int k = static_cast<int>(it.col()); k >= 0 && !uses[static_cast<size_t>(k)];
             k = model.parents[static_cast<size_t>(k)])
          uses[static_cast<size_t>(k)] = 1;
    if (muscle_of[static_cast<size_t>(v)] >= 0)
      for (int k : of_muscle[static_cast<size_t>(muscle_of[static_cast<size_t>(v)])]) uses[static_cast<size_t>(k)] = 1;
    if (resolved == PoseCorrectives::PoseBlendShapes) add_blend_shape_joints(model, v, uses);
    for (int k = 0; k < J; ++k)
      if (uses[static_cast<size_t>(k)]) dependencies[static_cast<size_t>(v)].push_back(k);
  }
  return dependencies;
}

}  // namespace varen::model
