#include "varen/registration/arap.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>

#include "varen/model/parallel_for.h"

namespace varen::registration {

Eigen::SparseMatrix<double> cotangent_weights(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& faces) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(6 * faces.rows()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      // The angle at corner k faces the edge (i, j) of the other two corners.
      const int i = faces(f, (k + 1) % 3), j = faces(f, (k + 2) % 3), apex = faces(f, k);
      const Eigen::Vector3d a = rest.row(i) - rest.row(apex), b = rest.row(j) - rest.row(apex);
      const double sine = a.cross(b).norm();
      const double half_cot = sine > 0.0 ? 0.5 * a.dot(b) / sine : 0.0;
      entries.emplace_back(i, j, half_cot);
      entries.emplace_back(j, i, half_cot);
    }
  }
  Eigen::SparseMatrix<double> weights(rest.rows(), rest.rows());
  weights.setFromTriplets(entries.begin(), entries.end());
  for (Eigen::Index k = 0; k < weights.nonZeros(); ++k) weights.valuePtr()[k] = std::max(0.0, weights.valuePtr()[k]);
  return weights;
}

Eigen::SparseMatrix<double> cotangent_laplacian(const Eigen::SparseMatrix<double>& weights) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(weights.nonZeros() + weights.cols()));
  for (Eigen::Index c = 0; c < weights.outerSize(); ++c) {
    double sum = 0.0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(weights, c); it; ++it) {
      entries.emplace_back(it.row(), c, -it.value());
      sum += it.value();
    }
    entries.emplace_back(c, c, sum);
  }
  Eigen::SparseMatrix<double> laplacian(weights.rows(), weights.cols());
  laplacian.setFromTriplets(entries.begin(), entries.end());
  return laplacian;
}

Rotations arap_rotations(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                         const Eigen::MatrixX3d& current, int threads) {
  Rotations rotations(static_cast<size_t>(rest.rows()), Eigen::Matrix3d::Identity());
  model::parallel_for_chunks(rest.rows(), threads, [&](long long begin, long long end) {
    for (Eigen::Index i = begin; i < end; ++i) {
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      for (Eigen::SparseMatrix<double>::InnerIterator it(weights, i); it; ++it) {
        const Eigen::Vector3d e_rest = (rest.row(i) - rest.row(it.row())).transpose();
        const Eigen::Vector3d e_now = (current.row(i) - current.row(it.row())).transpose();
        covariance.noalias() += it.value() * e_rest * e_now.transpose();
      }
      if (covariance.isZero(0.0)) continue;
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d u = svd.matrixU();
      Eigen::Matrix3d rotation = svd.matrixV() * u.transpose();
      if (rotation.determinant() < 0.0) {
        u.col(2) = -u.col(2);  // The smallest singular value's direction: the nearest proper rotation.
        rotation = svd.matrixV() * u.transpose();
      }
      rotations[static_cast<size_t>(i)] = rotation;
    }
  });
  return rotations;
}

Eigen::MatrixX3d arap_rhs(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                          const Rotations& rotations) {
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(rest.rows(), 3);
  for (Eigen::Index i = 0; i < weights.outerSize(); ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (Eigen::SparseMatrix<double>::InnerIterator it(weights, i); it; ++it) {
      const Eigen::Vector3d e_rest = (rest.row(i) - rest.row(it.row())).transpose();
      sum += 0.5 * it.value() * (rotations[static_cast<size_t>(i)] + rotations[static_cast<size_t>(it.row())]) * e_rest;
    }
    rhs.row(i) = sum.transpose();
  }
  return rhs;
}

double arap_energy(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                   const Eigen::MatrixX3d& current, const Rotations& rotations) {
  double energy = 0.0;
  for (Eigen::Index i = 0; i < weights.outerSize(); ++i)
    for (Eigen::SparseMatrix<double>::InnerIterator it(weights, i); it; ++it) {
      const Eigen::Vector3d e_rest = (rest.row(i) - rest.row(it.row())).transpose();
      const Eigen::Vector3d e_now = (current.row(i) - current.row(it.row())).transpose();
      energy += 0.5 * it.value() * (e_now - rotations[static_cast<size_t>(i)] * e_rest).squaredNorm();
    }
  return energy;
}

}  // namespace varen::registration
