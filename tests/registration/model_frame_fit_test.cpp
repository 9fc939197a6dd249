// A model whose file is z up (the official VAREN's frame), brought into the canonical frame when
// it loads, fits a scan of one of its own instances: the fit, written back in the model's own
// frame, poses the file's model onto the scan and is not turned.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "tube_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/model_preparation.h"
#include "varen/model/model_frame.h"
#include "varen/model/rotation.h"
#include "varen/registration/prototype_fit.h"

namespace varen::registration {
namespace {

Schedule short_schedule(const model::BodyModel& model) {
  return parse_schedule(nlohmann::json::parse(R"({
    "pose_prior_epsilon": 0.05, "robust_loss": "cauchy", "robust_scale_mm": 20,
    "stages": [
      {"name": "rigid", "free": ["global_orient", "transl"], "outer_iterations": 3, "max_iterations": 10,
       "max_distance_mm": 100, "weights": {"scan_to_mesh": 1, "mesh_to_scan": 1}},
      {"name": "pose", "free": ["global_orient", "transl", "body_pose", "betas"], "outer_iterations": 8,
       "max_iterations": 15, "max_distance_mm": 30,
       "weights": {"scan_to_mesh": 4, "mesh_to_scan": 4, "shape_prior": 1e-4, "pose_prior": 1e-4}}
    ]})"),
                        "test schedule", model);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::AngleAxisd(model::rotation_matrix(a).transpose() * model::rotation_matrix(b)).angle() * 180.0 / M_PI;
}

TEST(ModelFrameFit, AZUpModelFitsItsInstanceInItsOwnFrameWithoutTurning) {
  const model::BodyModel tube = testing::make_tube_model();
  // The file: the tube turned into a z-up frame (its y becomes z).
  const Eigen::Matrix3d C = model::canonical_rotation(model::parse_model_axes("x-forward,z-up", "test"));
  model::BodyModel file = model::rotate_model(tube, C.transpose());
  file.own_to_canonical.setIdentity();
  model::ModelPreparationOptions options;
  options.axes = "x-forward,z-up";
  const model::BodyModel canonical = model::prepare_model(file, "tube-z-up", options).model;

  // The scan: an instance of the file's model, in the file's frame, turned 30 degrees about its up.
  model::Params truth = model::Params::zero(file);
  truth.global_orient = Eigen::Vector3d(0.0, 0.0, 30.0 * M_PI / 180.0);
  truth.transl = Eigen::Vector3d(0.3, -0.2, 0.1);
  truth.body_pose.row(0) << 0.0, 0.1, 0.2;
  truth.betas = Eigen::Vector3d(0.4, -0.3, 0.2);
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(file, truth).vertices;
  mesh.faces = file.faces;
  const model::PointCloud scan = cleaning::sample_mesh_surface(mesh, 4000, 3);

  FitOptions fit_options;
  fit_options.threads = 1;
  const FitResult fit = fit_prototype(canonical, scan, {}, short_schedule(canonical), fit_options);
  const model::Params own = model::params_in_own_frame(canonical, fit.params);
  const double error = (model::evaluate(file, own).vertices - mesh.vertices).rowwise().norm().mean();
  EXPECT_LT(error, 0.005);
  EXPECT_LT(angle_deg(own.global_orient, truth.global_orient), 5.0);
}

}  // namespace
}  // namespace varen::registration
