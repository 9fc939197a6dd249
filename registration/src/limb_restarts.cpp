#include "varen/registration/limb_restarts.h"

#include <algorithm>

#include "varen/model/error.h"

namespace varen::registration {

std::vector<int> limb_vertices(const model::BodyModel& model, int joint) {
  if (joint < 0 || joint >= model.num_joints())
    throw Error("model '" + model.name + "' has no joint " + std::to_string(joint));
  // parents[j] < j, so one pass in joint order marks every joint below `joint`.
  std::vector<bool> in_limb(static_cast<size_t>(model.num_joints()), false);
  in_limb[static_cast<size_t>(joint)] = true;
  for (int j = joint + 1; j < model.num_joints(); ++j)
    in_limb[static_cast<size_t>(j)] = in_limb[static_cast<size_t>(model.parents[static_cast<size_t>(j)])];
  std::vector<int> vertices;
  for (int v = 0; v < model.num_vertices(); ++v) {
    int strongest = -1;
    double weight = -1.0;
    for (model::SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it)
      if (it.value() > weight) {
        weight = it.value();
        strongest = static_cast<int>(it.col());
      }
    if (strongest >= 0 && in_limb[static_cast<size_t>(strongest)]) vertices.push_back(v);
  }
  return vertices;
}

double mean_distance_to_scan(const Eigen::MatrixX3d& vertices, const std::vector<int>& subset, const ScanIndex& scan) {
  if (subset.empty()) return 0.0;
  Eigen::MatrixX3d queries(static_cast<Eigen::Index>(subset.size()), 3);
  for (size_t r = 0; r < subset.size(); ++r) queries.row(static_cast<Eigen::Index>(r)) = vertices.row(subset[r]);
  std::vector<int> rows;
  std::vector<double> distances;
  scan.nearest(queries, rows, distances);
  double sum = 0.0;
  for (double d : distances) sum += d;
  return sum / static_cast<double>(distances.size());
}

double truncated_chamfer(const Eigen::MatrixX3d& vertices, const ScanIndex& scan, double cap) {
  const auto capped_mean = [cap](const std::vector<double>& distances) {
    double sum = 0.0;
    for (double d : distances) sum += std::min(d, cap);
    return distances.empty() ? 0.0 : sum / static_cast<double>(distances.size());
  };
  std::vector<int> rows;
  std::vector<double> to_scan, to_mesh;
  scan.nearest(vertices, rows, to_scan);
  const ScanIndex mesh(vertices, Eigen::MatrixX3d());
  mesh.nearest(scan.points(), rows, to_mesh);
  return capped_mean(to_scan) + capped_mean(to_mesh);
}

Eigen::MatrixX3d strided_points(const Eigen::MatrixX3d& points, int count) {
  if (count <= 0 || points.rows() <= count) return points;
  const Eigen::Index stride = (points.rows() + count - 1) / count;
  Eigen::MatrixX3d kept((points.rows() + stride - 1) / stride, 3);
  for (Eigen::Index r = 0; r < kept.rows(); ++r) kept.row(r) = points.row(r * stride);
  return kept;
}

double restart_score(const model::BodyModel& model, const model::Params& params, const ScanIndex& sample, double cap,
                     model::PoseCorrectives correctives) {
  model::EvaluateOptions evaluation;
  evaluation.resolution = model::Resolution::Low;
  evaluation.correctives = correctives;
  return truncated_chamfer(model::evaluate(model, params, evaluation).vertices, sample, cap);
}

LimbSearch search_limb_starts(const model::BodyModel& model, const model::Params& landed,
                              const Eigen::MatrixX3d& previous_pose, const ScanIndex& scan, const ScanIndex& sample,
                              const LimbRestarts& restarts, model::PoseCorrectives correctives) {
  model::EvaluateOptions evaluation;
  evaluation.resolution = model::Resolution::Low;
  evaluation.correctives = correctives;
  const Eigen::MatrixX3d landed_vertices = model::evaluate(model, landed, evaluation).vertices;
  LimbSearch search;
  search.start = landed;
  search.landed_score = search.start_score = truncated_chamfer(landed_vertices, sample, restarts.cap);
  const auto try_start = [&](const model::Params& candidate) {
    if (const double score = restart_score(model, candidate, sample, restarts.cap, correctives);
        score < search.start_score) {
      search.start_score = score;
      search.start = candidate;
    }
  };
  for (const LimbRestart& limb : restarts.limbs) {
    std::vector<int> end = limb_vertices(model, limb.joints.back());
    end.erase(std::remove_if(end.begin(), end.end(), [&](int v) { return v >= landed_vertices.rows(); }), end.end());
    if (mean_distance_to_scan(landed_vertices, end, scan) <= restarts.trigger) continue;
    search.limbs.push_back(model.joint_names[static_cast<size_t>(limb.joints.front())]);
    model::Params reset = search.start;
    for (int joint : limb.joints) reset.body_pose.row(joint - 1) = previous_pose.row(joint - 1);
    try_start(reset);
    for (int pass = 0; pass < restarts.passes; ++pass)
      for (size_t k = 0; k < limb.joints.size(); ++k) {
        const model::Params base = search.start;
        const int row = limb.joints[k] - 1;
        model::Params previous = base;
        previous.body_pose.row(row) = previous_pose.row(row);
        try_start(previous);
        for (double angle : limb.angles[k]) {
          model::Params turned = base;
          turned.body_pose(row, limb.axis) += angle;
          try_start(turned);
        }
      }
  }
  return search;
}

}  // namespace varen::registration
