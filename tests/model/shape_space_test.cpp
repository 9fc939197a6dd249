#include "varen/model/shape_space.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

#include "varen/model/error.h"

namespace {

using varen::model::ShapeSpace;
using varen::model::ShapeSpaceOptions;

Eigen::MatrixX3d unstack(const Eigen::VectorXd& stacked) {
  Eigen::MatrixX3d shape(stacked.size() / 3, 3);
  for (Eigen::Index v = 0; v < shape.rows(); ++v) shape.row(v) = stacked.segment<3>(3 * v).transpose();
  return shape;
}

// Prototypes mean + sum_k sigma_k c_nk u_k with orthonormal u_k and coefficient columns c_k that
// are exactly centred, mutually orthogonal and of unit sample variance: PCA must return sigma_k,
// +-u_k and +-c_k.
struct SyntheticPrototypes {
  std::vector<Eigen::MatrixX3d> shapes;
  Eigen::MatrixX3d mean;
  Eigen::MatrixXd units;         // (3V) x K
  Eigen::VectorXd sigmas;        // K
  Eigen::MatrixXd coefficients;  // N x K
};

SyntheticPrototypes make_prototypes(int V, int N, const Eigen::VectorXd& sigmas, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  auto gaussian = [&](Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(random);
    return m;
  };
  const int K = static_cast<int>(sigmas.size());
  SyntheticPrototypes p;
  p.sigmas = sigmas;
  p.mean = gaussian(V, 3);
  p.units =
      Eigen::HouseholderQR<Eigen::MatrixXd>(gaussian(3 * V, K)).householderQ() * Eigen::MatrixXd::Identity(3 * V, K);
  // Orthonormal columns orthogonal to the all-ones vector, scaled to unit sample variance.
  Eigen::MatrixXd basis(N, K + 1);
  basis << Eigen::VectorXd::Ones(N), gaussian(N, K);
  const Eigen::MatrixXd q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(basis).householderQ() * Eigen::MatrixXd::Identity(N, K + 1);
  p.coefficients = q.rightCols(K) * std::sqrt(N - 1.0);
  for (int n = 0; n < N; ++n) {
    p.shapes.push_back(p.mean + unstack(p.units * sigmas.asDiagonal() * p.coefficients.row(n).transpose()));
  }
  return p;
}

TEST(ShapeSpace, RecoversKnownComponentsOfSyntheticPrototypes) {
  Eigen::VectorXd sigmas(3);
  sigmas << 0.2, 0.05, 0.01;
  const SyntheticPrototypes p = make_prototypes(50, 12, sigmas, 3);
  const ShapeSpace space = varen::model::build_shape_space(p.shapes);
  ASSERT_EQ(space.num_components(), 3);  // the remaining 8 directions carry no variance
  EXPECT_LT((space.mean - p.mean).cwiseAbs().maxCoeff(), 1e-12);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(space.standard_deviations(k), sigmas(k), 1e-12);
    const Eigen::VectorXd unit = space.directions.col(k) / space.standard_deviations(k);
    const double sign = unit.dot(p.units.col(k)) > 0 ? 1.0 : -1.0;
    EXPECT_LT((unit - sign * p.units.col(k)).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((space.prototype_betas.col(k) - sign * p.coefficients.col(k)).cwiseAbs().maxCoeff(), 1e-9) << k;
    // Unit sample variance of the betas: the directions carry the scale.
    EXPECT_NEAR(space.prototype_betas.col(k).squaredNorm() / 11.0, 1.0, 1e-9);
  }
  EXPECT_NEAR(space.total_variance, sigmas.squaredNorm(), 1e-12);
  EXPECT_NEAR(space.explained_variance_ratio(0), 0.04 / sigmas.squaredNorm(), 1e-12);
  EXPECT_NEAR(space.explained_variance_ratio.sum(), 1.0, 1e-12);
}

TEST(ShapeSpace, PrototypesAreReconstructedFromTheirBetas) {
  Eigen::VectorXd sigmas(4);
  sigmas << 0.3, 0.1, 0.03, 0.02;
  const SyntheticPrototypes p = make_prototypes(30, 9, sigmas, 11);
  const ShapeSpace space = varen::model::build_shape_space(p.shapes);
  for (size_t n = 0; n < p.shapes.size(); ++n) {
    const Eigen::MatrixX3d rebuilt = space.mean + unstack(space.directions * space.prototype_betas.row(n).transpose());
    EXPECT_LT((rebuilt - p.shapes[n]).cwiseAbs().maxCoeff(), 1e-12) << n;
  }
}

TEST(ShapeSpace, KeepsTheRequestedNumberOfLeadingComponents) {
  Eigen::VectorXd sigmas(4);
  sigmas << 0.3, 0.1, 0.03, 0.02;
  const SyntheticPrototypes p = make_prototypes(30, 9, sigmas, 5);
  ShapeSpaceOptions options;
  options.num_components = 2;
  const ShapeSpace space = varen::model::build_shape_space(p.shapes, options);
  ASSERT_EQ(space.num_components(), 2);
  EXPECT_NEAR(space.standard_deviations(1), 0.1, 1e-12);
  EXPECT_NEAR(space.explained_variance_ratio.sum(), 0.1 / sigmas.squaredNorm(), 1e-12);
  options.num_components = 20;  // more than the data holds: clipped to the 4 real ones
  EXPECT_EQ(varen::model::build_shape_space(p.shapes, options).num_components(), 4);
}

TEST(ShapeSpace, SignConventionIsDeterministic) {
  Eigen::VectorXd sigmas(2);
  sigmas << 0.3, 0.1;
  const SyntheticPrototypes p = make_prototypes(20, 6, sigmas, 8);
  const ShapeSpace space = varen::model::build_shape_space(p.shapes);
  for (int k = 0; k < 2; ++k) {
    Eigen::Index largest = 0;
    space.directions.col(k).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(space.directions(largest, k), 0.0);
  }
  std::vector<Eigen::MatrixX3d> reversed(p.shapes.rbegin(), p.shapes.rend());
  EXPECT_LT((varen::model::build_shape_space(reversed).directions - space.directions).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ShapeSpace, RejectsPrototypesThatCannotFormASpace) {
  const Eigen::MatrixX3d a = Eigen::MatrixX3d::Random(10, 3);
  EXPECT_THROW(varen::model::build_shape_space({a}), varen::Error);
  EXPECT_THROW(varen::model::build_shape_space({a, Eigen::MatrixX3d::Random(9, 3)}), varen::Error);
  Eigen::MatrixX3d bad = a;
  bad(3, 1) = std::nan("");
  EXPECT_THROW(varen::model::build_shape_space({a, bad}), varen::Error);
  EXPECT_THROW(varen::model::build_shape_space({Eigen::MatrixX3d(0, 3), Eigen::MatrixX3d(0, 3)}), varen::Error);
}

}  // namespace
