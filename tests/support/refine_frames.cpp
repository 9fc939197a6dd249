#include "support/refine_frames.h"

#include "varen/cleaning/normal_estimation.h"
#include "varen/model/evaluate.h"
#include "varen/registration/correspondences.h"
#include "varen/tools/simulator/capture_layout.h"
#include "varen/tools/simulator/offset_field.h"
#include "varen/tools/simulator/part_vertices.h"
#include "varen/tools/simulator/synth_random.h"

namespace varen::testing {

using registration::vertex_normals;

RefineFrame simulate_refine_frame(const model::BodyModel& model, std::uint64_t seed,
                                  const std::vector<std::string>& removed) {
  tools::SynthRandom random(seed);
  RefineFrame frame;
  frame.truth = model::Params::zero(model);
  for (Eigen::Index b = 0; b < frame.truth.betas.size(); ++b) frame.truth.betas[b] = random.normal();
  for (Eigen::Index i = 0; i < frame.truth.body_pose.size(); ++i)
    frame.truth.body_pose.data()[i] = random.uniform(-3.0, 3.0) * M_PI / 180.0;
  const Eigen::VectorXd offsets = tools::smooth_offset_field(model.v_template, tools::OffsetFieldOptions{}, random);
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, frame.truth).vertices;
  mesh.faces = model.faces;
  mesh.vertices += (vertex_normals(mesh.vertices, mesh.faces).array().colwise() * offsets.array()).matrix();
  frame.truth_vertices = mesh.vertices;

  tools::CaptureOptions capture;
  capture.handler_enabled = false;
  capture.floor.enabled = false;
  capture.points_per_frame = 60000;
  capture.seed = seed;
  if (!removed.empty()) capture.removed_vertices = tools::part_vertices(model, removed);
  const tools::CaptureLayout layout =
      tools::plan_capture(mesh, tools::find_horse_anchors(mesh, Eigen::Vector3d::UnitY(), &model.parts), capture);
  const tools::ScanCapture scan = tools::capture_frame(mesh, layout, 0);
  std::vector<Eigen::Index> kept, horse;
  for (Eigen::Index i = 0; i < scan.size(); ++i) {
    const auto label = static_cast<tools::PointLabel>(scan.labels[i]);
    if (label == tools::PointLabel::Horse) horse.push_back(i);
    if (label == tools::PointLabel::Horse || label == tools::PointLabel::Outlier) kept.push_back(i);
  }
  frame.scan.points = scan.points(kept, Eigen::all);
  frame.horse_points = scan.points(horse, Eigen::all);
  frame.scan.normals = cleaning::estimate_normals(frame.scan, frame.scan);
  return frame;
}

model::Params perturbed_params(const model::Params& truth, std::uint64_t seed, double scale) {
  tools::SynthRandom random(seed);
  model::Params p = truth;
  const double degree = scale * M_PI / 180.0;
  for (Eigen::Index i = 0; i < p.body_pose.size(); ++i) p.body_pose.data()[i] += 0.3 * degree * random.normal();
  for (int c = 0; c < 3; ++c) {
    p.global_orient[c] += 0.2 * degree * random.normal();
    p.transl[c] += scale * 0.002 * random.normal();
  }
  for (Eigen::Index b = 0; b < p.betas.size(); ++b) p.betas[b] += scale * 0.05 * random.normal();
  return p;
}

}  // namespace varen::testing
