#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <limits>

#include "varen/model/error.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/fit.h"

namespace varen::registration {
namespace {

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
}

Eigen::Vector3d axis_angle_of(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

// Applies x -> R x + t to the posed model by changing only global_orient and transl: the root
// rotates about its rest position j0, so v = R0 (x - j0) + j0 + transl for the root's part.
model::Params apply_rigid(const model::BodyModel& model, const model::Params& params, const Eigen::Matrix3d& R,
                          const Eigen::Vector3d& t) {
  model::EvaluateOptions options;
  options.vertex_subset = {0};
  const Eigen::Vector3d j0 = model::evaluate(model, params, options).rest_joints.row(0).transpose();
  model::Params out = params;
  out.global_orient = axis_angle_of(R * rotation_of(params.global_orient));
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

model::Params align_to_landmarks(const model::BodyModel& model, const model::Params& params, const Landmarks& landmarks) {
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

model::Params align_principal_axes(const model::BodyModel& model, const model::Params& params,
                                   const cleaning::PointCloud& scan) {
  if (scan.empty()) throw Error("rigid initialisation: the scan has no points");
  model::EvaluateOptions options;
  options.resolution = model::Resolution::Low;
  const Eigen::MatrixX3d vertices = model::evaluate(model, params, options).vertices;
  Eigen::Vector3d model_centroid, scan_centroid;
  Eigen::Matrix3d model_axes, scan_axes;
  principal_frame(vertices, model_centroid, model_axes);
  principal_frame(scan.points, scan_centroid, scan_axes);

  const ScanIndex scan_index(scan.points, Eigen::MatrixX3d());
  const int stride = std::max<int>(1, static_cast<int>(scan.size() / 2000));
  Eigen::MatrixX3d scan_sample(static_cast<Eigen::Index>((scan.size() + stride - 1) / stride), 3);
  for (Eigen::Index r = 0; r < scan_sample.rows(); ++r) scan_sample.row(r) = scan.points.row(r * stride);

  double best_score = std::numeric_limits<double>::infinity();
  Eigen::Matrix3d best_R = Eigen::Matrix3d::Identity();
  for (const double s0 : {1.0, -1.0})
    for (const double s1 : {1.0, -1.0}) {
      Eigen::Matrix3d flipped = model_axes;
      flipped.col(0) *= s0;
      flipped.col(1) *= s1;
      Eigen::Matrix3d R = scan_axes * flipped.transpose();
      if (R.determinant() < 0) {
        flipped.col(2) *= -1.0;
        R = scan_axes * flipped.transpose();
      }
      const Eigen::MatrixX3d moved =
          ((vertices.rowwise() - model_centroid.transpose()) * R.transpose()).rowwise() + scan_centroid.transpose();
      std::vector<int> rows;
      std::vector<double> d_model, d_scan;
      scan_index.nearest(moved, rows, d_model);
      const ScanIndex model_index(moved, Eigen::MatrixX3d());
      model_index.nearest(scan_sample, rows, d_scan);
      double score = 0.0;
      for (double d : d_model) score += d / static_cast<double>(d_model.size());
      for (double d : d_scan) score += d / static_cast<double>(d_scan.size());
      if (score < best_score) {
        best_score = score;
        best_R = R;
      }
    }
  return apply_rigid(model, params, best_R, scan_centroid - best_R * model_centroid);
}

}  // namespace varen::registration
