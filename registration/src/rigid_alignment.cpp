#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/rotation.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/rigid_alignment.h"

namespace varen::registration {
namespace {

// Eigen's closed form rather than model::rotation_matrix: the two differ in the last bits, and
// this rotation is where every fit starts.
Eigen::Matrix3d rotation_of(const Eigen::Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
}

// Applies x -> R x + t to the posed model by changing only global_orient and transl: the root
// rotates about its rest position j0, so v = R0 (x - j0) + j0 + transl for the root's part.
model::Params apply_rigid(const model::BodyModel& model, const model::Params& params, const Eigen::Matrix3d& R,
                          const Eigen::Vector3d& t) {
  model::EvaluateOptions options;
  options.vertex_subset = {0};
  const Eigen::Vector3d j0 = model::evaluate(model, params, options).rest_joints.row(0).transpose();
  model::Params out = params;
  out.global_orient = model::axis_angle(R * rotation_of(params.global_orient));
  out.transl = R * (j0 + params.transl) + t - j0;
  return out;
}

void principal_frame(const Eigen::MatrixX3d& points, Eigen::Vector3d& centroid, Eigen::Matrix3d& axes) {
  centroid = points.colwise().mean().transpose();
  const Eigen::MatrixX3d centred = points.rowwise() - centroid.transpose();
  const Eigen::Matrix3d covariance = centred.transpose() * centred / static_cast<double>(points.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  axes = solver.eigenvectors().rowwise().reverse();  // Columns: largest variance first.
}

}  // namespace

model::Params align_to_landmarks(const model::BodyModel& model, const model::Params& params,
                                 const Landmarks& landmarks) {
  if (landmarks.size() < 3)
    throw Error("rigid initialisation needs at least 3 landmarks, got " + std::to_string(landmarks.size()));
  model::EvaluateOptions options;
  for (const auto& entry : landmarks) options.vertex_subset.push_back(model.landmark_vertex(entry.first));
  const Eigen::MatrixX3d model_points = model::evaluate(model, params, options).vertices;
  Eigen::Matrix3Xd source(3, static_cast<Eigen::Index>(landmarks.size())), target(3, source.cols());
  Eigen::Index k = 0;
  for (const auto& entry : landmarks) {
    source.col(k) = model_points.row(k).transpose();
    target.col(k) = entry.second;
    ++k;
  }
  const Eigen::Matrix4d T = Eigen::umeyama(source, target, false);
  return apply_rigid(model, params, T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>());
}

namespace {

constexpr int kSearchIterations = 20;  // ICP iterations per candidate: converges from ~30 degrees off.

// Rigid ICP of the posed low-resolution model onto the scan: closest pairs both ways, the pairs
// beyond `trim` times the median distance dropped (unseen parts, leftovers), Umeyama without
// scale on the rest. Returns the accumulated motion and, in `score`, the mean of both directions'
// distances capped at kScoreCap, so a part the scan does not show costs a bounded amount.
constexpr double kScoreCap = 0.1;  // Metres.
constexpr double kTrim = 2.5;

double capped_mean(const std::vector<double>& distances) {
  double sum = 0.0;
  for (double d : distances) sum += std::min(d, kScoreCap);
  return distances.empty() ? kScoreCap : sum / static_cast<double>(distances.size());
}

Eigen::Matrix4d rigid_icp(const Eigen::MatrixX3d& model_points, const ScanIndex& scan_index,
                          const Eigen::MatrixX3d& scan_sample, const Eigen::Matrix4d& start, int iterations,
                          double& score) {
  Eigen::Matrix4d T = start;
  std::vector<int> rows_m, rows_s;
  std::vector<double> d_m, d_s;
  for (int it = 0;; ++it) {
    const Eigen::MatrixX3d moved =
        (model_points * T.topLeftCorner<3, 3>().transpose()).rowwise() + T.topRightCorner<3, 1>().transpose();
    scan_index.nearest(moved, rows_m, d_m);
    const ScanIndex model_index(moved, Eigen::MatrixX3d());
    model_index.nearest(scan_sample, rows_s, d_s);
    score = 0.5 * (capped_mean(d_m) + capped_mean(d_s));
    if (it == iterations) return T;
    std::vector<double> all(d_m);
    all.insert(all.end(), d_s.begin(), d_s.end());
    std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
    const double cut = kTrim * all[all.size() / 2];
    std::vector<Eigen::Vector3d> from, to;
    for (size_t r = 0; r < d_m.size(); ++r)
      if (d_m[r] <= cut) {
        from.push_back(moved.row(static_cast<Eigen::Index>(r)).transpose());
        to.push_back(scan_index.points().row(rows_m[r]).transpose());
      }
    for (size_t r = 0; r < d_s.size(); ++r)
      if (d_s[r] <= cut) {
        from.push_back(moved.row(rows_s[r]).transpose());
        to.push_back(scan_sample.row(static_cast<Eigen::Index>(r)).transpose());
      }
    if (from.size() < 3) return T;
    Eigen::Matrix3Xd source(3, static_cast<Eigen::Index>(from.size())), target(3, source.cols());
    for (size_t k = 0; k < from.size(); ++k) {
      source.col(static_cast<Eigen::Index>(k)) = from[k];
      target.col(static_cast<Eigen::Index>(k)) = to[k];
    }
    T = Eigen::umeyama(source, target, false) * T;
  }
}

// The candidate starts of a search: the model's principal axes onto the scan's, with the four
// proper rotations that flip the body axis and the second axis (the upright and the rolled
// horse both among them); ICP then decides.
std::vector<Eigen::Matrix4d> principal_axes_candidates(const Eigen::MatrixX3d& model_points,
                                                       const Eigen::MatrixX3d& scan) {
  Eigen::Vector3d model_centroid, scan_centroid;
  Eigen::Matrix3d model_axes, scan_axes;
  principal_frame(model_points, model_centroid, model_axes);
  principal_frame(scan, scan_centroid, scan_axes);
  std::vector<Eigen::Matrix4d> candidates;
  for (const double s0 : {1.0, -1.0})
    for (const double s1 : {1.0, -1.0}) {
      Eigen::Matrix3d flipped = model_axes;
      flipped.col(0) *= s0;
      flipped.col(1) *= s1;
      if ((scan_axes * flipped.transpose()).determinant() < 0) flipped.col(2) *= -1.0;
      Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
      T.topLeftCorner<3, 3>() = scan_axes * flipped.transpose();
      T.topRightCorner<3, 1>() = scan_centroid - T.topLeftCorner<3, 3>() * model_centroid;
      candidates.push_back(T);
    }
  return candidates;
}

model::Params rigid_search(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                           bool keep_current_candidate) {
  if (scan.empty()) throw Error("rigid initialisation: the scan has no points");
  model::EvaluateOptions options;
  options.resolution = model::Resolution::Low;
  const Eigen::MatrixX3d vertices = model::evaluate(model, params, options).vertices;
  const ScanIndex scan_index(scan.points, Eigen::MatrixX3d());
  const Eigen::Index stride = std::max<Eigen::Index>(1, scan.size() / 2000);
  Eigen::MatrixX3d scan_sample((scan.size() + stride - 1) / stride, 3);
  for (Eigen::Index r = 0; r < scan_sample.rows(); ++r) scan_sample.row(r) = scan.points.row(r * stride);

  std::vector<Eigen::Matrix4d> candidates = principal_axes_candidates(vertices, scan.points);
  if (keep_current_candidate) candidates.push_back(Eigen::Matrix4d::Identity());
  double best_score = std::numeric_limits<double>::infinity();
  Eigen::Matrix4d best = Eigen::Matrix4d::Identity();
  for (const Eigen::Matrix4d& start : candidates) {
    double score = 0.0;
    const Eigen::Matrix4d T = rigid_icp(vertices, scan_index, scan_sample, start, kSearchIterations, score);
    if (score < best_score) {
      best_score = score;
      best = T;
    }
  }
  return apply_rigid(model, params, best.topLeftCorner<3, 3>(), best.topRightCorner<3, 1>());
}

}  // namespace

model::Params align_principal_axes(const model::BodyModel& model, const model::Params& params,
                                   const model::PointCloud& scan) {
  return rigid_search(model, params, scan, false);
}

model::Params place_rigidly(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                            const Landmarks& landmarks) {
  if (landmarks.size() >= 3) return align_to_landmarks(model, params, landmarks);
  return rigid_search(model, params, scan, true);
}

}  // namespace varen::registration
