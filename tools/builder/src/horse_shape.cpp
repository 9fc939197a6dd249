#include "varen/tools/builder/horse_shape.h"

#include "varen/model/io/json_config.h"
#include "varen/model/shape_space.h"
#include "varen/tools/builder/horse_prototypes.h"
#include "varen/tools/builder/limb_scaling.h"

namespace varen::tools {
namespace {

using model::JsonField;

const std::string kKey = "shape_variation";

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd x = a.array() - a.mean(), y = b.array() - b.mean();
  const double denominator = x.norm() * y.norm();
  return denominator > 0.0 ? x.dot(y) / denominator : 0.0;
}

std::vector<LimbScaling> parse_limbs(const JsonField& limbs) {
  std::vector<LimbScaling> out;
  for (const JsonField& item : limbs.elements()) {
    item.expect_keys({"name", "joints", "scale", "axes"});
    LimbScaling limb;
    limb.name = item["name"].text();
    limb.joints = item["joints"].texts();
    limb.scale = item["scale"].number();
    limb.axes = item["axes"].numbers(3);
    out.push_back(limb);
  }
  return out;
}

}  // namespace

void add_horse_shape_space(model::BodyModel& rig, const nlohmann::json& recipe, HorseShapeReport* report,
                           const std::string& source) {
  const JsonField variation = JsonField(recipe, source)[kKey];
  // The keys of generate_horse_prototypes and this function's own.
  variation.expect_keys({"seed", "height_landmark", "standing_legs", "build_effects", "factors", "breeds",
                         "pca_components", "limb_scaling"});
  const int components = variation["pca_components"].integer();
  if (components < 2) throw variation["pca_components"].error("expected at least 2 (size and build)");
  const std::vector<LimbScaling> limbs = parse_limbs(variation["limb_scaling"]);

  const HorsePrototypes prototypes = generate_horse_prototypes(rig, variation.value(), source);
  model::ShapeSpaceOptions options;
  options.num_components = components;
  model::ShapeSpace space = model::build_shape_space(prototypes.vertices, options);
  if (space.num_components() < components) {
    throw variation["pca_components"].error("the prototypes span only " + std::to_string(space.num_components()) +
                                            " components, " + std::to_string(components) + " requested");
  }
  // Betas 0 and 1 read as size and build: flip each so +1 is larger / heavier.
  for (int k = 0; k < 2; ++k) {
    if (correlation(space.prototype_betas.col(k), prototypes.factors.col(k)) < 0.0) {
      space.directions.col(k) *= -1.0;
      space.prototype_betas.col(k) *= -1.0;
    }
  }

  model::BodyModel shaped = rig;
  shaped.v_template = space.mean;
  shaped.shapedirs.resize(3 * rig.num_vertices(), components + static_cast<int>(limbs.size()));
  shaped.shapedirs.leftCols(components) = space.directions;
  for (size_t i = 0; i < limbs.size(); ++i) {
    try {
      shaped.shapedirs.col(components + static_cast<int>(i)) = limb_scaling_direction(shaped, limbs[i]);
    } catch (const Error& error) {
      throw variation["limb_scaling"][i].error(error.what());
    }
  }

  if (report) {
    report->num_prototypes = static_cast<int>(prototypes.vertices.size());
    report->min_withers_height = prototypes.withers_heights.minCoeff();
    report->max_withers_height = prototypes.withers_heights.maxCoeff();
    report->explained_variance_ratio.assign(space.explained_variance_ratio.data(),
                                            space.explained_variance_ratio.data() + components);
    report->size_correlation = correlation(space.prototype_betas.col(0), prototypes.factors.col(0));
    report->build_correlation = correlation(space.prototype_betas.col(1), prototypes.factors.col(1));
    report->max_joint_regression_error = 0.0;
    for (size_t n = 0; n < prototypes.vertices.size(); ++n) {
      const Eigen::MatrixX3d regressed = rig.J_regressor * prototypes.vertices[n];
      report->max_joint_regression_error =
          std::max(report->max_joint_regression_error, (regressed - prototypes.joints[n]).rowwise().norm().maxCoeff());
    }
    report->beta_names.clear();
    for (int k = 0; k < components; ++k) report->beta_names.push_back("pca" + std::to_string(k));
    for (const LimbScaling& limb : limbs) report->beta_names.push_back(limb.name);
  }
  rig = std::move(shaped);
}

}  // namespace varen::tools
