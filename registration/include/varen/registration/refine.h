#pragma once
// Model-free refinement at full resolution (paper section 3.1): every vertex of the posed model
// mesh moves to follow the scan where the model was not expressive enough.
//
// Energy over the V x 3 vertices X (metres), minimised by local/global iterations:
//   E = w_s2m (V / N) sum_p rho(d_p) |sum_k b_pk x_{c_pk} - p|^2         scan points to the surface
//     + w_m2s sum_v rho(d_v) |x_v - t_v|^2                               vertices to the scan
//     + w_arap E_arap(X, R; M)                                           arap.h, rest shape M
//     + sum_v c_v |x_v - m_v|^2                                          coupling to the model fit
// M (rows m_v) is the posed model mesh of the fit, N the scan's point count. Scan-to-mesh pairs each
// scan point with its closest surface point (face c_p, barycentric b_p); mesh-to-scan pairs each
// vertex with its nearest scan point q, targeting q itself, or the foot of x_v on q's tangent plane
// when the scan has normals (point-to-plane, so the scan's sampling does not pull vertices
// sideways). Both drop pairs farther than `max_distance` or whose normals disagree by more than
// `max_normal_angle_deg`; rho(d) = 1 / (1 + d^2 / robust_scale^2) (Cauchy weights, fixed per
// correspondence update). c_v is `coupling_weight` where vertex v has data (a scan point within
// `data_radius`, or a scan point attached to one of its faces) and `coupling_weight_no_data`
// elsewhere (holes, the occluded belly, a part left out), so the result falls back to the model.
// Vertices in BodyModel::fixed_vertices keep their model position exactly.
//
// With RefineOptions::extend_without_data, the vertices without data in the last update then take
// the biharmonic extension of the other vertices' displacement (displacement_extension.h) instead
// of the model's surface, so the parts the scanner did not see move smoothly with those it saw.
// Wherever that makes a self-intersection the solve's result does not have, the extension is
// blended back towards that result (intersection_revert.h, 4 rings first, whatever
// intersection_revert_rings says).
//
// Each outer iteration re-pairs and refactors the linear system (one sparse Cholesky, Eigen's
// SimplicialLDLT on the V x V pattern of the mesh; analysed once per stage), then runs
// `arap_iterations` local (rotations) / global (one solve per coordinate) steps.
//
// Coarse stages (RefineOptions::coarse_stages) run first when the start is far from the scan, in
// order, each a whole refinement whose rest shape and coupling target M is the previous stage's
// result (the model mesh for the first); the options themselves are the last stage. A model fit
// centimetres away is out of reach of one stage at the fine settings: its far pairs are dropped or
// weigh nothing, the vertices there count as without data and stay at the model while their
// neighbours follow the scan, and the surface folds into lumps between them. Stiff stages with a
// wide reach first move whole regions smoothly (non-rigid ICP with decreasing stiffness), and the
// fine stage then only has millimetres to go.
//
// With intersection_revert_rings > 0, each coarse stage's result is blended back around every
// self-intersection it made that the model fit does not have (intersection_revert.h), towards
// that stage's start, before the next stage starts from it. Last (after the extension, if any),
// the refined surface is blended back the same way: towards the fine stage's start when coarse
// stages ran (their smooth result, which already reached the scan), else towards the model fit,
// and to the model fit wherever that is not enough. So a refined mesh never passes
// through itself where the model fit did not; RefineResult says how many pairs were undone and how
// many vertices gave up detail.

#include <Eigen/Core>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/fit_metrics.h"
#include "varen/registration/intersection_revert.h"
#include "varen/registration/mesh_checks.h"

namespace varen::registration {

enum class RefineSolver {
  // Local rotations / global sparse Cholesky solves (Sorkine and Alexa): the default, faster.
  LocalGlobal,
  // Ceres (sparse normal Cholesky) over positions and angle-axis rotations jointly, for the same
  // energy and correspondences; kept to compare the two (docs/BENCHMARKS.md "Refinement").
  Ceres,
};

// Defaults were measured on simulated scans (docs/BENCHMARKS.md "Refinement").
struct RefineOptions {
  // Weight of scan points to the surface. The term is normalised by points per vertex (V / N), so
  // scans of any density weigh about the same per vertex.
  double scan_to_mesh_weight = 1.0;
  // Weight of vertices to their nearest scan points.
  double mesh_to_scan_weight = 1.0;
  // Weight of the ARAP term. Higher keeps the model's local shape (smoother, less noise); lower
  // follows the scan closer.
  double arap_weight = 1.0;
  // Coupling to the model fit where a vertex has data: a light pull that keeps vertices from
  // sliding along the surface.
  double coupling_weight = 0.02;
  // Coupling where a vertex has no data: high, so holes fall back to the model.
  double coupling_weight_no_data = 10.0;
  // A vertex has data when its nearest scan point is within this distance (metres).
  double data_radius = 0.01;
  // Pairs farther than this are dropped (metres): more than the model fit's misfit, less than a
  // missing part or a handler leftover.
  double max_distance = 0.03;
  // Pairs whose normals make a larger angle are dropped (degrees); keeps the far side of thin
  // parts (ears, tail) apart. Checked only when the scan has normals.
  double max_normal_angle_deg = 60.0;
  // Scale of the Cauchy weights (metres): pairs much farther than this weigh little.
  double robust_scale = 0.005;
  // Correspondence updates (each refactors the system).
  int outer_iterations = 6;
  // Local/global ARAP steps per correspondence update (with RefineSolver::Ceres: Ceres
  // iterations per update, 3 x this).
  int arap_iterations = 3;
  RefineSolver solver = RefineSolver::LocalGlobal;
  // Stop early when 95 % of the vertices moved less than this in an outer iteration (metres).
  double tolerance = 1e-5;
  // Worker threads for the correspondences and the local step; 0 = every core.
  int threads = 0;
  // Pose correctives of the model mesh (refine_registration only).
  model::PoseCorrectives correctives = model::PoseCorrectives::Auto;
  // Stages run before these options, each starting from the previous one's result (see above).
  // Their own coarse_stages, threads and compute_metrics are ignored.
  std::vector<RefineOptions> coarse_stages;
  // The coarse stages run only when the mean distance of the scan points to the starting mesh
  // (RefineResult::model_metrics) exceeds this (metres): a fit already within millimetres needs
  // no long reach, and the stiff stages' weak coupling would only let its vertices slide along
  // the surface.
  double coarse_stages_above = 0.004;
  // First blend width (vertex rings) of the revert of new self-intersections
  // (IntersectionRevertOptions::rings); 0 keeps them.
  int intersection_revert_rings = 4;
  // Replace the displacement of the vertices without data by the biharmonic extension of the
  // others' (see above). For a fit centimetres off everywhere (a prototype's personal shape), where
  // the model's surface in the unseen parts is as far off as elsewhere; a fit within millimetres
  // (a tracked frame) loses nothing by keeping it.
  bool extend_without_data = false;
  // Compute RefineResult::metrics, model_metrics and check (closest points of every scan point
  // twice, and CGAL's self-intersection test twice). Off for timing the solver alone.
  bool compute_metrics = true;
};

struct RefineResult {
  Eigen::MatrixX3d vertices;        // V x 3 refined vertices (metres, the scan's frame).
  Eigen::MatrixX3d model_vertices;  // V x 3 posed model mesh the refinement started from (and ARAP's rest).
  Eigen::MatrixX3d displacement;    // V x 3: vertices - model_vertices.
  Eigen::VectorXi has_data;         // V: 1 where the vertex had data in the last update, else 0.
  FitMetrics metrics;               // Of the refined mesh.
  FitMetrics model_metrics;         // Of the model fit, for comparison.
  DistanceStats mesh_to_scan_data;  // Refined mesh-to-scan over the vertices with data only (mm).
  DeformationCheck check;           // Flipped faces and new self-intersections against the model mesh.
  int iterations = 0;               // Outer iterations run, over all stages.
  int coarse_stages_run = 0;        // 0, or all of RefineOptions::coarse_stages.
  // New self-intersections the stages (and the extension) made and the reverts undid, and the
  // vertices they moved back, summed over the reverts (0 and 0 with intersection_revert_rings 0
  // and no extension, or on a non-manifold mesh).
  int intersections_reverted = 0;
  int reverted_vertices = 0;
  // Vertices without data whose displacement was extended (0 without extend_without_data).
  int extended_vertices = 0;
  double seconds = 0.0;             // Wall time of the solve (metrics excluded).
};

// Refines the mesh of `params` (a model fit of `scan`) at full resolution. Throws varen::Error
// when the scan is empty, `params` do not fit `model` (model::evaluate's checks) or the solve
// diverges (non-finite vertices).
RefineResult refine_registration(const model::BodyModel& model, const model::Params& params,
                                 const model::PointCloud& scan, const RefineOptions& options = {});

// The same on any triangle mesh: `model_vertices` V x 3 (rest shape and coupling target), `faces`
// F x 3, `fixed` vertex ids that never move. Throws varen::Error when the scan is empty, the mesh
// has no faces, a face or fixed index is outside [0, V), or the solve diverges.
RefineResult refine_mesh(const Eigen::MatrixX3d& model_vertices, const Eigen::MatrixX3i& faces,
                         const std::vector<int>& fixed, const model::PointCloud& scan,
                         const RefineOptions& options = {});

}  // namespace varen::registration
