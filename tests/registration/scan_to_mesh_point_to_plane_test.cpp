// Stage::scan_to_mesh_point_to_plane (schedule.h). A closest-point pair pins a scan point to one
// surface point for a whole Ceres solve, so point-to-point moves a start that is slid along the
// body only part of the way per correspondence update; point-to-plane measures the true distance
// to first order and gets there in a few updates.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tube_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/registration/tracking.h"

namespace varen::registration {
namespace {

using nlohmann::json;

json one_stage(const json& point_to_plane) {
  return json::parse(R"({"robust_loss": "cauchy", "robust_scale_mm": 100,
    "stages": [{"name": "pose", "free": ["global_orient", "transl", "body_pose"], "outer_iterations": 3,
                "max_iterations": 10, "scan_samples": 0,
                "weights": {"scan_to_mesh": 1, "pose_prior": 1e-4}, "scan_to_mesh_point_to_plane": )" +
                     point_to_plane.dump() + "}]}");
}

TEST(ScanToMeshPointToPlane, ReadFromTheStageDefaultFalseAndCheckedToBeABoolean) {
  const model::BodyModel model = testing::make_tube_model();
  EXPECT_TRUE(parse_schedule(one_stage(true), "s.json", model).stages[0].scan_to_mesh_point_to_plane);
  json document = one_stage(true);
  document["stages"][0].erase("scan_to_mesh_point_to_plane");
  EXPECT_FALSE(parse_schedule(document, "s.json", model).stages[0].scan_to_mesh_point_to_plane);
  for (const json& bad : {json(0), json("yes")}) {
    try {
      parse_schedule(one_stage(bad), "s.json", model);
      ADD_FAILURE() << bad.dump() << " was accepted";
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find("s.json: key 'stages[0].scan_to_mesh_point_to_plane'"),
                std::string::npos)
          << error.what();
    }
  }
}

TEST(ScanToMeshPointToPlane, RecoversAStartSlidAlongTheBodyInThreeUpdates) {
  const model::BodyModel model = testing::make_tube_model();
  model::Params truth = model::Params::zero(model);
  truth.betas = Eigen::Vector3d(0.4, -0.5, 0.3);
  truth.body_pose.row(2) = Eigen::RowVector3d(0.0, 0.0, 0.2);  // The neck bent.
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, truth).vertices;
  mesh.faces = model.faces;
  const model::PointCloud scan = cleaning::sample_mesh_surface(mesh, 3000, 5);
  // The previous frame: 4 cm along the tube's axis and the neck 0.1 rad less bent. Its surface
  // lies within about a centimetre of the scan's, so every closest point is near but slid.
  model::Params previous = truth;
  previous.transl.x() += 0.04;
  previous.body_pose(2, 2) -= 0.1;
  FitOptions options;
  options.threads = 1;
  options.compute_metrics = false;
  auto error_mm = [&](bool point_to_plane) {
    const FitResult result =
        track_frame(model, scan, {}, previous, parse_schedule(one_stage(point_to_plane), "s.json", model), options);
    return 1e3 * (model::evaluate(model, result.params).vertices - mesh.vertices).rowwise().norm().mean();
  };
  const double start = 1e3 * (model::evaluate(model, previous).vertices - mesh.vertices).rowwise().norm().mean();
  const double point_to_plane = error_mm(true), point_to_point = error_mm(false);
  // From a 42 mm start, point-to-plane is within a millimetre after three updates (the scan is
  // exact: what is left is convergence); point-to-point is still sliding after the same three.
  EXPECT_LT(point_to_plane, 1.0) << "start " << start << " mm";
  EXPECT_GT(point_to_point, 4.0 * point_to_plane)
      << "start " << start << " mm, point-to-plane " << point_to_plane << " mm";
}

}  // namespace
}  // namespace varen::registration
