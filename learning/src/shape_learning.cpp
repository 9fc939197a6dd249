#include "varen/learning/shape_learning.h"

#include <Eigen/Cholesky>
#include <filesystem>

#include "stacked_vertices.h"
#include "varen/model/error.h"
#include "varen/model/io/json_config.h"

namespace varen::learning {
namespace {

using RowMatrix3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Mean, PCA and limb directions of `shapes` as a model's v_template and shapedirs.
model::BodyModel shaped_model(const model::BodyModel& base, const std::vector<Eigen::MatrixX3d>& shapes,
                              const ShapeLearningOptions& options, int max_components, model::ShapeSpace* space_out) {
  model::ShapeSpaceOptions pca;
  pca.num_components = max_components;
  model::ShapeSpace space = model::build_shape_space(shapes, pca);
  model::BodyModel shaped = base;
  shaped.v_template = space.mean;
  const int limbs = static_cast<int>(options.limb_scaling.size());
  shaped.shapedirs.resize(3 * base.num_vertices(), space.num_components() + limbs);
  shaped.shapedirs.leftCols(space.num_components()) = space.directions;
  for (int i = 0; i < limbs; ++i)
    shaped.shapedirs.col(space.num_components() + i) = tools::limb_scaling_direction(shaped, options.limb_scaling[i]);
  if (space_out) *space_out = std::move(space);
  return shaped;
}

LeaveOneOutError reconstruction_error(const model::BodyModel& space, const RestPrototype& prototype,
                                      int pca_components) {
  const Eigen::VectorXd residual = detail::stacked_vertices(prototype.vertices) - detail::stacked_vertices(space.v_template);
  const Eigen::MatrixXd& B = space.shapedirs;
  const Eigen::VectorXd betas = (B.transpose() * B).ldlt().solve(B.transpose() * residual);
  const Eigen::VectorXd error = residual - B * betas;
  const Eigen::VectorXd distances =
      Eigen::Map<const RowMatrix3>(error.data(), space.num_vertices(), 3).rowwise().norm();
  LeaveOneOutError result;
  result.horse = prototype.horse;
  result.pca_components = pca_components;
  result.mean_mm = 1e3 * distances.mean();
  result.max_mm = 1e3 * distances.maxCoeff();
  return result;
}

}  // namespace

ShapeLearningResult learn_shape_space(const model::BodyModel& base, const std::vector<RestPrototype>& prototypes,
                                      const ShapeLearningOptions& options) {
  if (prototypes.size() < 2)
    throw Error("shape learning: " + std::to_string(prototypes.size()) +
                " prototype(s); a shape space needs at least two horses");
  if (options.pca_components < 0) throw Error("shape learning: pca_components must be >= 0");
  std::vector<Eigen::MatrixX3d> shapes;
  for (const RestPrototype& prototype : prototypes) {
    if (prototype.vertices.rows() != base.num_vertices())
      throw file_error(prototype.mesh_path, std::to_string(prototype.vertices.rows()) + " vertices, the model '" +
                                                base.name + "' has " + std::to_string(base.num_vertices()));
    shapes.push_back(prototype.vertices);
  }
  ShapeLearningResult result;
  result.model = shaped_model(base, shapes, options, options.pca_components, &result.space);
  for (int k = 0; k < result.space.num_components(); ++k) result.beta_names.push_back("pca" + std::to_string(k));
  for (const tools::LimbScaling& limb : options.limb_scaling) result.beta_names.push_back(limb.name);

  if (prototypes.size() < 3) return result;
  for (size_t n = 0; n < prototypes.size(); ++n) {
    std::vector<Eigen::MatrixX3d> others;
    for (size_t m = 0; m < prototypes.size(); ++m)
      if (m != n) others.push_back(shapes[m]);
    // The same number of components as the full space, as far as N - 1 shapes span.
    const int components = std::min<int>(result.space.num_components(), static_cast<int>(others.size()) - 1);
    model::ShapeSpace space;
    const model::BodyModel without = shaped_model(base, others, options, components, &space);
    result.leave_one_out.push_back(reconstruction_error(without, prototypes[n], space.num_components()));
  }
  return result;
}

ShapeLearningOptions read_shape_learning_config(const std::string& path) {
  const nlohmann::json document = model::read_json_file(path);
  const model::JsonField root(document, path);
  root.expect_keys({"description", "pca_components", "limb_scaling"});
  ShapeLearningOptions options;
  if (root.has("pca_components")) {
    options.pca_components = root["pca_components"].integer();
    if (options.pca_components < 0) throw root["pca_components"].error("expected an integer >= 0");
  }
  if (root.has("limb_scaling")) {
    for (const model::JsonField& item : root["limb_scaling"].elements()) {
      item.expect_keys({"name", "joints", "scale", "axes"});
      tools::LimbScaling limb;
      limb.name = item["name"].text();
      limb.joints = item["joints"].texts();
      limb.scale = item["scale"].number();
      limb.axes = item["axes"].numbers(3);
      options.limb_scaling.push_back(limb);
    }
  }
  return options;
}

std::string default_shape_learning_config_path() {
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "learn_shape.json").string();
}

}  // namespace varen::learning
