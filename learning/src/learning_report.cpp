#include "varen/learning/learning_report.h"

#include <cmath>
#include <vector>

namespace varen::learning {
namespace {

nlohmann::json group_json(const std::vector<HeldOutFrameError>& frames, FrameRole role) {
  int count = 0;
  double target = 0.0, residual = 0.0;
  for (const HeldOutFrameError& frame : frames) {
    if (frame.role != role) continue;
    ++count;
    target += frame.target_rms_mm;
    residual += frame.residual_rms_mm;
  }
  if (count == 0) return {{"frames", 0}, {"target_rms_mm", nullptr}, {"residual_rms_mm", nullptr}};
  return {{"frames", count}, {"target_rms_mm", target / count}, {"residual_rms_mm", residual / count}};
}

}  // namespace

nlohmann::json shape_learning_json(const ShapeLearningResult& result, const std::vector<RestPrototype>& prototypes,
                                   const HoldoutOptions& holdout, const std::string& run,
                                   const std::string& model_out) {
  nlohmann::json horses = nlohmann::json::array();
  for (const RestPrototype& prototype : prototypes) horses.push_back(prototype.horse);
  std::vector<double> ratio, cumulative, deviations;
  double sum = 0.0;
  for (int k = 0; k < result.space.num_components(); ++k) {
    ratio.push_back(result.space.explained_variance_ratio[k]);
    sum += ratio.back();
    cumulative.push_back(sum);
    deviations.push_back(1e3 * result.space.standard_deviations[k] / std::sqrt(result.model.num_vertices()));
  }
  nlohmann::json leave_one_out = nlohmann::json::array();
  double mean = 0.0;
  for (const LeaveOneOutError& error : result.leave_one_out) {
    leave_one_out.push_back({{"horse", error.horse},
                             {"pca_components", error.pca_components},
                             {"mean_mm", error.mean_mm},
                             {"max_mm", error.max_mm}});
    mean += error.mean_mm / result.leave_one_out.size();
  }
  return {{"kind", "shape"},
          {"run", run},
          {"model_out", model_out},
          {"prototypes", horses},
          {"held_out_horses", holdout.horses},
          {"beta_names", result.beta_names},
          {"pca_components", result.space.num_components()},
          {"explained_variance_ratio", ratio},
          {"cumulative_explained_variance", cumulative},
          {"component_rms_mm", deviations},
          {"leave_one_out", leave_one_out},
          {"leave_one_out_mean_mm", result.leave_one_out.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean)}};
}

nlohmann::json deformation_learning_json(const DeformationLearningResult& result,
                                         const DeformationLearningOptions& options, const std::string& run,
                                         const std::string& model_out, double seconds) {
  nlohmann::json frames = nlohmann::json::array();
  for (const HeldOutFrameError& frame : result.held_out) {
    frames.push_back({{"horse", frame.horse},
                      {"sequence", frame.sequence},
                      {"frame", frame.frame},
                      {"set", frame.role == FrameRole::HeldOutHorse ? "out_shape" : "in_shape"},
                      {"target_rms_mm", frame.target_rms_mm},
                      {"residual_rms_mm", frame.residual_rms_mm}});
  }
  return {{"kind", deformer_kind_name(options.kind)},
          {"run", run},
          {"model_out", model_out},
          {"training_frames", result.training_frames},
          {"training_rms_mm", result.training_rms_mm},
          {"training_target_rms_mm", result.training_target_rms_mm},
          {"boundary_vertices", result.boundary_vertices},
          {"groups", result.groups},
          {"holdout", {{"every_kth_frame", options.holdout.every_kth_frame}, {"horses", options.holdout.horses}}},
          {"in_shape", group_json(result.held_out, FrameRole::HeldOutFrame)},
          {"out_shape", group_json(result.held_out, FrameRole::HeldOutHorse)},
          {"held_out", frames},
          {"seconds", seconds}};
}

}  // namespace varen::learning
