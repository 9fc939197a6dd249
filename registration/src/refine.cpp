#include "varen/registration/refine.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "refine_ceres.h"
#include "refine_system.h"
#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "varen/model/stopwatch.h"
#include "varen/registration/arap.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/displacement_extension.h"

namespace varen::registration {
namespace {

using detail::PointTerm;

double cauchy_weight(double distance, double scale) { return 1.0 / (1.0 + distance * distance / (scale * scale)); }

struct Pairing {
  std::vector<PointTerm> terms;
  Eigen::VectorXi has_data;
};

// The data terms of the current surface and which vertices have data.
Pairing pair_with_scan(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, const ScanIndex& index,
                       const RefineOptions& options, int threads) {
  const Eigen::MatrixX3d& scan = index.points();
  const bool scan_normals = index.has_normals();
  const double min_cosine = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
  const Eigen::Index V = vertices.rows();
  Pairing pairing;
  pairing.has_data = Eigen::VectorXi::Zero(V);

  const double s2m_scale = options.scan_to_mesh_weight * static_cast<double>(V) / static_cast<double>(scan.rows());
  for (const SurfacePoint& p : closest_surface_points(vertices, faces, scan, {}, threads)) {
    if (p.distance > options.max_distance) continue;
    if (scan_normals) {
      const Eigen::Vector3d a = vertices.row(p.corners[0]), b = vertices.row(p.corners[1]),
                            c = vertices.row(p.corners[2]);
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.dot(index.normals().row(p.scan_point).transpose()) < min_cosine * n.norm()) continue;
    }
    PointTerm term;
    term.corners = p.corners;
    term.barycentric = p.barycentric;
    term.target = scan.row(p.scan_point).transpose();
    term.weight = s2m_scale * cauchy_weight(p.distance, options.robust_scale);
    for (int k = 0; k < 3; ++k) pairing.has_data[p.corners[k]] = 1;
    pairing.terms.push_back(term);
  }

  std::vector<int> ids(static_cast<size_t>(V));
  for (Eigen::Index v = 0; v < V; ++v) ids[static_cast<size_t>(v)] = static_cast<int>(v);
  NearestScanOptions nearest;
  nearest.max_distance = options.max_distance;
  nearest.max_normal_angle_deg = options.max_normal_angle_deg;
  const Eigen::MatrixX3d normals = vertex_normals(vertices, faces);
  for (const VertexMatch& match : index.match_vertices(ids, vertices, normals, nearest)) {
    const Eigen::Vector3d x = vertices.row(match.vertex).transpose();
    const Eigen::Vector3d q = scan.row(match.scan_point).transpose();
    PointTerm term;
    term.corners = Eigen::Vector3i::Constant(match.vertex);
    double distance = match.distance;
    term.target = q;
    if (scan_normals) {
      const Eigen::Vector3d n = index.normals().row(match.scan_point).transpose();
      distance = std::abs(n.dot(x - q));
      term.target = x - n * n.dot(x - q);
    }
    term.weight = options.mesh_to_scan_weight * cauchy_weight(distance, options.robust_scale);
    if (match.distance <= options.data_radius) pairing.has_data[match.vertex] = 1;
    pairing.terms.push_back(term);
  }
  return pairing;
}

void check_inputs(const Eigen::MatrixX3d& model_vertices, const Eigen::MatrixX3i& faces, const std::vector<int>& fixed,
                  const model::PointCloud& scan) {
  if (scan.empty()) throw Error("refinement: the scan has no points");
  if (faces.rows() == 0) throw Error("refinement: the mesh has no faces");
  const Eigen::Index V = model_vertices.rows();
  if (faces.minCoeff() < 0 || faces.maxCoeff() >= V)
    throw Error("refinement: a face index is outside the mesh's " + std::to_string(V) + " vertices");
  for (int v : fixed)
    if (v < 0 || v >= V)
      throw Error("refinement: fixed vertex " + std::to_string(v) + " is outside the mesh's " + std::to_string(V) +
                  " vertices");
}

struct StageResult {
  Eigen::MatrixX3d vertices;
  Eigen::VectorXi has_data;
  int iterations = 0;
};

// One stage: `rest` is ARAP's rest shape and the coupling target; the vertices start there.
StageResult refine_stage(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& faces, const std::vector<int>& fixed,
                         const ScanIndex& index, const RefineOptions& options, int threads) {
  const Eigen::SparseMatrix<double> weights = cotangent_weights(rest, faces);
  detail::RefineSystem system(cotangent_laplacian(weights), options.arap_weight, fixed, rest);
  StageResult stage;
  Eigen::MatrixX3d current = rest;
  for (int outer = 0; outer < options.outer_iterations; ++outer) {
    const Pairing pairing = pair_with_scan(current, faces, index, options, threads);
    Eigen::VectorXd coupling(current.rows());
    for (Eigen::Index v = 0; v < coupling.size(); ++v)
      coupling[v] = pairing.has_data[v] ? options.coupling_weight : options.coupling_weight_no_data;
    const Eigen::MatrixX3d before = current;
    if (options.solver == RefineSolver::Ceres) {
      current = detail::solve_with_ceres(weights, rest, current, arap_rotations(weights, rest, current, threads),
                                         pairing.terms, coupling, fixed, options.arap_weight,
                                         3 * options.arap_iterations, threads);
    } else {
      system.factorize(pairing.terms, coupling);
      for (int step = 0; step < options.arap_iterations; ++step)
        current = system.solve(arap_rhs(weights, rest, arap_rotations(weights, rest, current, threads)));
    }
    stage.has_data = pairing.has_data;
    ++stage.iterations;
    // The 95th percentile, not the largest move: a few vertices whose closest scan point switches
    // between two near points keep moving by millimetres long after the surface has settled.
    if (1e-3 * displacement_stats_mm(current - before).p95 < options.tolerance) break;
  }
  stage.vertices = std::move(current);
  return stage;
}

}  // namespace

RefineResult refine_mesh(const Eigen::MatrixX3d& model_vertices, const Eigen::MatrixX3i& faces,
                         const std::vector<int>& fixed, const model::PointCloud& scan, const RefineOptions& options) {
  check_inputs(model_vertices, faces, fixed, scan);
  RefineResult result;
  // The start's distances decide the coarse stages and are reported as model_metrics (outside the
  // solve's seconds).
  const int threads = model::resolve_threads(options.threads);
  if (options.compute_metrics || !options.coarse_stages.empty())
    result.model_metrics = surface_metrics(model_vertices, faces, scan, threads);
  const model::Stopwatch start;
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());

  result.model_vertices = model_vertices;
  Eigen::MatrixX3d current = model_vertices;
  std::vector<const RefineOptions*> stages;
  if (!options.coarse_stages.empty() &&
      result.model_metrics.scan_to_mesh.mean > 1e3 * options.coarse_stages_above)  // Millimetres.
    for (const RefineOptions& stage : options.coarse_stages) stages.push_back(&stage);
  result.coarse_stages_run = static_cast<int>(stages.size());
  stages.push_back(&options);
  IntersectionRevertOptions revert_options;
  revert_options.rings = options.intersection_revert_rings;
  Eigen::MatrixX3d stage_start;
  for (const RefineOptions* stage : stages) {
    stage_start = current;
    StageResult refined = refine_stage(current, faces, fixed, index, *stage, threads);
    current = std::move(refined.vertices);
    result.has_data = std::move(refined.has_data);
    result.iterations += refined.iterations;
    // A solve that diverged must not reach a writer or the metrics as if it were a surface.
    if (!current.allFinite()) throw Error("refinement diverged: the refined vertices are not finite");
    // Each coarse stage hands the next one a surface without new self-intersections, so the last
    // revert below always has a start to blend towards and never falls back to the model fit.
    if (stage != stages.back() && options.intersection_revert_rings > 0) {
      const IntersectionRevertResult undone =
          revert_new_self_intersections(model_vertices, current, faces, revert_options, &stage_start);
      current = undone.vertices;
      result.intersections_reverted += std::max(undone.new_self_intersections_before, 0);
      result.reverted_vertices += undone.reverted_vertices;
    }
  }
  if (options.extend_without_data) {
    Eigen::VectorXi known = result.has_data;
    for (int v : fixed) known[v] = 1;
    const Eigen::MatrixX3d extended =
        model_vertices + extend_displacement(model_vertices, faces, current - model_vertices, known);
    // An unseen inner thigh carried along with the outer one can pass through the other leg: the
    // extension gives way wherever it makes a pair the solve did not, whatever the solve's own
    // rule for its intersections.
    const IntersectionRevertResult undone = revert_new_self_intersections(current, extended, faces);
    current = undone.vertices;
    result.extended_vertices = static_cast<int>(known.size() - known.sum());
    result.intersections_reverted += std::max(undone.new_self_intersections_before, 0);
    result.reverted_vertices += undone.reverted_vertices;
  }
  std::optional<IntersectionRevertResult> revert;
  if (options.intersection_revert_rings > 0) {
    // Towards the last stage's start: the model fit, or after coarse stages their smooth surface
    // that already reached the scan, so giving up only the fine stage's detail keeps what they gained.
    revert = revert_new_self_intersections(model_vertices, current, faces, revert_options, &stage_start);
    current = revert->vertices;
    result.intersections_reverted += std::max(revert->new_self_intersections_before, 0);
    result.reverted_vertices += revert->reverted_vertices;
  }
  result.vertices = current;
  result.displacement = current - model_vertices;
  result.seconds = start.seconds();

  if (options.compute_metrics) {
    result.metrics = surface_metrics(current, faces, scan, threads);
    std::vector<int> rows;
    std::vector<double> distances, with_data;
    index.nearest(current, rows, distances);
    for (size_t v = 0; v < distances.size(); ++v)
      if (result.has_data[static_cast<Eigen::Index>(v)]) with_data.push_back(distances[v]);
    result.mesh_to_scan_data = distance_stats_mm(std::move(with_data));
    if (revert) {
      result.check.flipped_faces = count_flipped_faces(model_vertices, current, faces);
      result.check.reference_self_intersections = revert->reference_self_intersections;
      result.check.new_self_intersections = revert->new_self_intersections;
    } else {
      result.check = check_deformation(model_vertices, current, faces);
    }
  }
  return result;
}

RefineResult refine_registration(const model::BodyModel& model, const model::Params& params,
                                 const model::PointCloud& scan, const RefineOptions& options) {
  if (scan.empty()) throw Error("refinement: the scan has no points");
  model::EvaluateOptions evaluate_options;
  evaluate_options.correctives = options.correctives;
  const Eigen::MatrixX3d posed = model::evaluate(model, params, evaluate_options).vertices;
  return refine_mesh(posed, model.faces, model.fixed_vertices, scan, options);
}

}  // namespace varen::registration
