#pragma once
// Simulated frames for the refinement's targets and benchmark: `model` posed by random params
// (betas ~ N(0, 1), body_pose uniform in +-3 degrees) plus a smooth 4 mm offset field along the
// normals (what the shape space cannot express), scanned by the default simulated rig (1.5 mm
// range noise, 0.3% outliers; no floor or handler: cleaning is not under test), about 60k
// returns. The scan keeps the horse returns and the outliers, with normals estimated from it.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"

namespace varen::testing {

struct RefineFrame {
  model::Params truth;
  Eigen::MatrixX3d truth_vertices;  // V x 3: posed model + offsets, the scanned surface (metres).
  model::PointCloud scan;           // Horse returns and outliers, estimated normals.
  Eigen::MatrixX3d horse_points;    // The horse returns alone.
};

// `removed`: parts (with their descendants, tools::part_vertices) that return no points.
RefineFrame simulate_refine_frame(const model::BodyModel& model, std::uint64_t seed,
                                  const std::vector<std::string>& removed = {});

// `truth` perturbed like a good model fit: N(0, 0.3 degree) per body_pose component, N(0, 0.2
// degree) per global_orient component, N(0, 2 mm) per transl component, N(0, 0.05) per beta.
// Over the joint chains this moves hooves, ears and tail by several millimetres (mean vertex
// error 7-15 mm on the default horse). `scale` multiplies every standard deviation.
model::Params perturbed_params(const model::Params& truth, std::uint64_t seed, double scale = 1.0);

}  // namespace varen::testing
