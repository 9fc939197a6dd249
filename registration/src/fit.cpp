#include "varen/registration/fit.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "varen/model/error.h"
#include "varen/model/joint_dependencies.h"
#include "varen/model/parallel_for.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/parameter_blocks.h"

#include "model_point_cost.h"
#include "posed_points_callback.h"
#include "prior_costs.h"

namespace varen::registration {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Data residuals are in millimetres and averaged over the correspondences (schedule.h).
constexpr double kMillimetresPerMetre = 1000.0;

double correspondence_weight(const Schedule& schedule, const Stage& stage, double distance) {
  return robust_weight(schedule.robust_loss, distance, stage.robust_scale > 0.0 ? stage.robust_scale : schedule.robust_scale);
}

std::vector<int> strided_rows(Eigen::Index count, int samples) {
  std::vector<int> rows;
  if (samples <= 0 || samples >= count) {
    for (Eigen::Index r = 0; r < count; ++r) rows.push_back(static_cast<int>(r));
    return rows;
  }
  for (int k = 0; k < samples; ++k) rows.push_back(static_cast<int>(static_cast<double>(k) * count / samples));
  return rows;
}

// The unit normal of the face `corners`; empty for a degenerate face.
std::optional<Eigen::Vector3d> face_normal(const Eigen::MatrixX3d& vertices, const Eigen::Vector3i& corners) {
  const Eigen::Vector3d a = vertices.row(corners[0]).transpose(), b = vertices.row(corners[1]).transpose(),
                        c = vertices.row(corners[2]).transpose();
  const Eigen::Vector3d cross = (b - a).cross(c - a);
  const double norm = cross.norm();
  if (norm == 0.0) return std::nullopt;
  return Eigen::Vector3d(cross / norm);
}

// Everything one fit needs across stages.
struct FitContext {
  const model::BodyModel& model;
  const model::PointCloud& scan;
  const ScanIndex& scan_index;
  const Landmarks& landmarks;
  const Schedule& schedule;
  const FitOptions& options;
  Eigen::MatrixX3d reference_pose;  // (J-1) x 3 pose prior target.
  bool shape_fixed = false;
  std::vector<std::vector<int>> dependencies;  // model::vertex_joint_dependencies for the fit's correctives.
};

// At most this many targets share one data cost, so Ceres has several to evaluate in parallel.
// Larger blocks pay the per-call cost of posing the skeleton less often; 512 measured best
// against 128 and 256 on the tracking bench (docs/BENCHMARKS.md "Registration").
constexpr int kTargetsPerBlock = 512;

std::vector<PointTarget> data_targets(const FitContext& fit, const Stage& stage, const model::Params& params) {
  model::EvaluateOptions evaluate_options;
  evaluate_options.resolution = stage.resolution;
  evaluate_options.correctives = fit.options.correctives;
  const Eigen::MatrixX3d vertices = model::evaluate(fit.model, params, evaluate_options).vertices;
  const Eigen::MatrixX3i& faces = model::faces_of(fit.model, stage.resolution);
  std::vector<PointTarget> targets;

  if (stage.weights.scan_to_mesh > 0.0) {
    const std::vector<SurfacePoint> closest =
        closest_surface_points(vertices, faces, fit.scan.points, strided_rows(fit.scan.size(), stage.scan_samples));
    const double base = stage.weights.scan_to_mesh / static_cast<double>(closest.size());
    for (const SurfacePoint& p : closest) {
      PointTarget t;
      t.corners = p.corners;
      t.barycentric = p.barycentric;
      t.target = fit.scan.points.row(p.scan_point).transpose();
      t.scale = kMillimetresPerMetre * std::sqrt(base * correspondence_weight(fit.schedule, stage, p.distance));
      if (stage.scan_to_mesh_point_to_plane) t.normal = face_normal(vertices, p.corners);
      targets.push_back(t);
    }
  }
  if (stage.weights.mesh_to_scan > 0.0) {
    const std::vector<int> ids = strided_rows(vertices.rows(), stage.mesh_samples);
    const Eigen::MatrixX3d normals = vertex_normals(vertices, faces);
    Eigen::MatrixX3d positions(static_cast<Eigen::Index>(ids.size()), 3), id_normals(positions.rows(), 3);
    for (size_t r = 0; r < ids.size(); ++r) {
      positions.row(static_cast<Eigen::Index>(r)) = vertices.row(ids[r]);
      id_normals.row(static_cast<Eigen::Index>(r)) = normals.row(ids[r]);
    }
    NearestScanOptions nearest;
    nearest.max_distance = stage.max_distance;
    nearest.max_normal_angle_deg = stage.max_normal_angle_deg;
    const std::vector<VertexMatch> matches = fit.scan_index.match_vertices(ids, positions, id_normals, nearest);
    const double base = stage.weights.mesh_to_scan / static_cast<double>(std::max<size_t>(1, matches.size()));
    for (const VertexMatch& m : matches) {
      PointTarget t = PointTarget::vertex(m.vertex, fit.scan.points.row(m.scan_point).transpose(),
                                          kMillimetresPerMetre * std::sqrt(base * correspondence_weight(fit.schedule, stage, m.distance)));
      // Point-to-plane when the scan has normals: sliding along the surface costs nothing, so the
      // sampling pattern of the scan does not bias the vertices.
      if (fit.scan.has_normals()) t.normal = fit.scan.normals.row(m.scan_point).transpose();
      targets.push_back(t);
    }
  }
  return targets;
}

std::vector<PointTarget> landmark_targets(const FitContext& fit, const Stage& stage) {
  std::vector<PointTarget> targets;
  if (stage.weights.landmarks <= 0.0 || fit.landmarks.empty()) return targets;
  const double scale = kMillimetresPerMetre * std::sqrt(stage.weights.landmarks / static_cast<double>(fit.landmarks.size()));
  for (const auto& [name, point] : fit.landmarks)
    targets.push_back(PointTarget::vertex(fit.model.landmark_vertex(name), point, scale));
  return targets;
}

int solve_once(const FitContext& fit, const Stage& stage, ParameterBlocks& blocks, double& initial_cost,
               double& final_cost) {
  const model::BodyModel& model = fit.model;
  const std::vector<double*>& pointers = blocks.blocks();
  const std::vector<int> sizes = blocks.block_sizes();
  const bool betas_free = stage.free_betas && !fit.shape_fixed && blocks.betas();
  // Free (optimised) per ParameterBlocks index: global_orient, transl, joints 1..J-1, betas.
  std::vector<bool> block_free(pointers.size(), false);
  block_free[0] = stage.free_global_orient;
  block_free[1] = stage.free_transl;
  for (int j : stage.free_joints) block_free[static_cast<size_t>(1 + j)] = true;
  if (blocks.betas()) block_free.back() = betas_free;

  // Declared before the problem, which holds a pointer to it and owns the costs it prepares.
  PosedPointsCallback evaluation(model::resolve_threads(fit.options.threads));
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = &evaluation;
  ceres::Problem problem(problem_options);
  for (size_t b = 0; b < pointers.size(); ++b) problem.AddParameterBlock(pointers[b], sizes[b]);

  model::EvaluateOptions data_options;
  data_options.resolution = stage.resolution;
  data_options.correctives = fit.options.correctives;
  const model::Params params = blocks.params();
  // Each group of targets becomes a cost over the blocks it depends on; the rest are held at
  // `params`, which they do not affect.
  auto add_point_costs = [&](std::vector<PointTarget> targets, const model::EvaluateOptions& options) {
    for (PointTargetGroup& group : group_point_targets(model, fit.dependencies, std::move(targets), kTargetsPerBlock)) {
      std::vector<double*> group_pointers;
      std::vector<bool> jacobian_wanted;
      for (int b : group.blocks) {
        group_pointers.push_back(pointers[static_cast<size_t>(b)]);
        jacobian_wanted.push_back(block_free[static_cast<size_t>(b)]);
      }
      auto* cost = new ModelPointCost(model, std::move(group.targets), options, group.blocks, params);
      problem.AddResidualBlock(cost, nullptr, group_pointers);
      evaluation.add(cost, group_pointers, std::move(jacobian_wanted));
    }
  };
  add_point_costs(data_targets(fit, stage, params), data_options);
  model::EvaluateOptions landmark_options;
  landmark_options.correctives = fit.options.correctives;
  add_point_costs(landmark_targets(fit, stage), landmark_options);
  if (betas_free && stage.weights.shape_prior > 0.0)
    problem.AddResidualBlock(new ShapePriorCost(blocks.num_betas(), stage.weights.shape_prior), nullptr, blocks.betas());
  for (int j : stage.free_joints) {
    const double weight = stage.weights.pose_prior * fit.schedule.joint_prior_weights[static_cast<size_t>(j)];
    if (weight > 0.0)
      problem.AddResidualBlock(new PosePriorCost(fit.reference_pose.row(j - 1).transpose(), weight,
                                                 fit.schedule.pose_prior_epsilon),
                               nullptr, blocks.joint(j));
  }
  if (problem.NumResidualBlocks() == 0) return 0;
  for (size_t b = 0; b < pointers.size(); ++b)
    if (!block_free[b]) problem.SetParameterBlockConstant(pointers[b]);

  ceres::Solver::Options solver;
  // The data costs list only the blocks they depend on, so J^T J is block-sparse: a leg's
  // residuals never meet the other legs' joints. The dense solver would multiply those zeros.
  solver.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
                                  ? ceres::SPARSE_NORMAL_CHOLESKY
                                  : ceres::DENSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = stage.max_iterations;
  // One Ceres thread: its per-thread partial sums of cost and gradient would otherwise change
  // with the scheduling, and so would the params' last bits. `evaluation` runs the model
  // evaluations, the expensive part, on model::resolve_threads(options.threads) threads.
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  initial_cost = summary.initial_cost;
  final_cost = summary.final_cost;
  return static_cast<int>(summary.iterations.size()) - 1;
}

FitResult run_stages(const FitContext& fit, const model::Params& start, Clock::time_point started) {
  FitResult result;
  ParameterBlocks blocks(fit.model, start);
  for (const Stage& stage : fit.schedule.stages) {
    const Clock::time_point stage_start = Clock::now();
    StageReport report;
    report.name = stage.name;
    for (int outer = 0; outer < stage.outer_iterations; ++outer) {
      double initial = 0.0, final = 0.0;
      report.iterations += solve_once(fit, stage, blocks, initial, final);
      if (outer == 0) report.initial_cost = initial;
      report.final_cost = final;
    }
    report.seconds = seconds_since(stage_start);
    result.stages.push_back(report);
  }
  result.params = blocks.params();
  if (fit.options.compute_metrics) result.metrics = fit_metrics(fit.model, result.params, fit.scan, fit.options.correctives);
  result.seconds = seconds_since(started);
  return result;
}

void check_landmarks(const model::BodyModel& model, const Landmarks& landmarks) {
  for (const auto& entry : landmarks) model.landmark_vertex(entry.first);
}

}  // namespace

FitResult fit_prototype(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                        const Schedule& schedule, const FitOptions& options, const model::Params* initial) {
  const Clock::time_point started = Clock::now();
  if (scan.empty()) throw Error("fit: the scan has no points");
  check_landmarks(model, landmarks);
  model::Params start = initial ? *initial : model::Params::zero(model);
  if (options.rigid_initialisation)
    start = landmarks.size() >= 3 ? align_to_landmarks(model, start, landmarks) : align_principal_axes(model, start, scan);
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());
  const FitContext fit{model, scan, index, landmarks, schedule, options,
                       Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3), false,
                       model::vertex_joint_dependencies(model, options.correctives)};
  return run_stages(fit, start, started);
}

FitResult track_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                      const model::Params& previous, const Schedule& schedule, const FitOptions& options) {
  const Clock::time_point started = Clock::now();
  if (scan.empty()) throw Error("track: the scan has no points");
  check_landmarks(model, landmarks);
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());
  model::Params start = previous;
  if (start.body_pose.rows() != model.num_joints() - 1) start.body_pose = Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3);
  const FitContext fit{model, scan, index, landmarks, schedule, options, start.body_pose, true,
                       model::vertex_joint_dependencies(model, options.correctives)};
  return run_stages(fit, start, started);
}

FitResult track_sequence_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                               const model::Params& previous, bool first_frame, const Schedule& schedule,
                               const FitOptions& options) {
  const Clock::time_point started = Clock::now();
  if (scan.empty()) throw Error("track: the scan has no points");
  check_landmarks(model, landmarks);
  FitResult result = track_frame(model, scan, landmarks,
                                 first_frame ? place_rigidly(model, previous, scan, landmarks) : previous, schedule, options);
  const bool check = options.compute_metrics && options.slip_scan_to_mesh_mm > 0.0;
  if (check && result.metrics.scan_to_mesh.median > options.slip_scan_to_mesh_mm) {
    FitResult rescue = track_frame(model, scan, landmarks, place_rigidly(model, previous, scan, landmarks), schedule, options);
    if (rescue.metrics.scan_to_mesh.median < result.metrics.scan_to_mesh.median) result = std::move(rescue);
  }
  result.seconds = seconds_since(started);
  return result;
}

std::vector<FitResult> track_sequence(const model::BodyModel& model, const std::vector<model::PointCloud>& frames,
                                      const std::vector<Landmarks>& landmarks, const model::Params& prototype,
                                      const Schedule& schedule, const FitOptions& options,
                                      const std::function<void(size_t, const FitResult&)>& on_frame) {
  std::vector<FitResult> results;
  const Landmarks none;
  model::Params previous = prototype;
  for (size_t i = 0; i < frames.size(); ++i) {
    results.push_back(track_sequence_frame(model, frames[i], i < landmarks.size() ? landmarks[i] : none, previous, i == 0,
                                           schedule, options));
    previous = results.back().params;
    if (on_frame) on_frame(i, results.back());
  }
  return results;
}

}  // namespace varen::registration
