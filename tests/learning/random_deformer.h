#pragma once
// A muscle deformer the learner can represent: the paper's initial selection of `model`'s muscles
// with decoders of random entries, uniform in [-amplitude, amplitude] (metres).

#include <cstdint>
#include <random>
#include <vector>

#include "varen/learning/muscle_learning.h"
#include "varen/model/body_model.h"

namespace varen::learning {

inline model::MuscleDeformer random_selected_deformer(const model::BodyModel& model, std::uint32_t seed,
                                                      double amplitude = 0.01) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-amplitude, amplitude);
  model::MuscleDeformer deformer;
  deformer.vertex_lists = muscle_vertex_lists(model);
  deformer.A = initial_muscle_selection(model, deformer.vertex_lists);
  deformer.W_m = deformer.A;
  for (const std::vector<int>& list : deformer.vertex_lists) {
    Eigen::MatrixXd decoder(3 * list.size(), deformer.A.cols());
    for (Eigen::Index i = 0; i < decoder.size(); ++i) decoder.data()[i] = uniform(random);
    deformer.decoders.push_back(decoder);
  }
  return deformer;
}

}  // namespace varen::learning
