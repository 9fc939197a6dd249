#include "weighted_columns.h"

#include <gtest/gtest.h>

#include <random>

namespace varen::model::detail {
namespace {

// A 1003 x 37 block of a 1010-row matrix: rows and columns that are no multiple of the vector
// width or of the four columns a pass takes, and a column stride that is not the row count.
struct Problem {
  Eigen::MatrixXd storage;
  Eigen::VectorXd vector;
  Eigen::VectorXd start;
  Eigen::Ref<const Eigen::MatrixXd> matrix() const { return storage.topRows(1003); }
};

Problem make_problem() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Problem problem;
  problem.storage = Eigen::MatrixXd::NullaryExpr(1010, 37, [&] { return value(rng); });
  problem.vector = Eigen::VectorXd::NullaryExpr(37, [&] { return value(rng); });
  for (int c : {0, 5, 6, 7, 36}) problem.vector[c] = 0.0;
  problem.start = Eigen::VectorXd::NullaryExpr(1003, [&] { return value(rng); });
  return problem;
}

TEST(NonzeroEntries, ListsTheNonzeroEntriesInOrder) {
  NonzeroEntries entries;
  entries.assign((Eigen::VectorXd(6) << 0.0, 2.0, -0.0, 0.0, -3.5, 1e-300).finished());
  EXPECT_EQ(entries.columns, (std::vector<int>{1, 4, 5}));
  EXPECT_EQ(entries.weights, (std::vector<double>{2.0, -3.5, 1e-300}));
}

void expect_adds_the_product(void (*build)(const double*, Eigen::Index, Eigen::Index, const NonzeroEntries&, double*)) {
  const Problem problem = make_problem();
  NonzeroEntries entries;
  entries.assign(problem.vector);
  Eigen::VectorXd y = problem.start;
  build(problem.storage.data(), 1003, problem.storage.rows(), entries, y.data());
  const Eigen::VectorXd expected = problem.start + problem.matrix() * problem.vector;
  EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(WeightedColumns, BaselineBuildAddsTheMatrixVectorProduct) {
  expect_adds_the_product(add_weighted_columns_baseline);
}

TEST(WeightedColumns, Avx2BuildAddsTheMatrixVectorProductWhenTheCpuHasIt) {
  if (!cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 with FMA";
  expect_adds_the_product(add_weighted_columns_avx2_fma);
}

TEST(WeightedColumns, DispatchTakesTheBuildTheCpuAllows) {
  const Problem problem = make_problem();
  NonzeroEntries entries;
  entries.assign(problem.vector);
  Eigen::VectorXd dispatched = problem.start;
  Eigen::VectorXd direct = problem.start;
  add_weighted_columns(problem.storage.data(), 1003, 1010, entries, dispatched.data());
  (cpu_has_avx2_fma() ? add_weighted_columns_avx2_fma : add_weighted_columns_baseline)(problem.storage.data(), 1003,
                                                                                        1010, entries, direct.data());
  EXPECT_EQ(dispatched, direct);
}

TEST(WeightedColumns, MatrixVectorProductReadsTheViewsStride) {
  const Problem problem = make_problem();
  Eigen::VectorXd y = problem.start;
  add_matrix_vector_product(problem.matrix(), problem.vector, y);
  EXPECT_LT((y - (problem.start + problem.matrix() * problem.vector)).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(WeightedColumns, AllZeroVectorLeavesYUnchanged) {
  const Problem problem = make_problem();
  Eigen::VectorXd y = problem.start;
  add_matrix_vector_product(problem.matrix(), Eigen::VectorXd::Zero(37), y);
  EXPECT_EQ(y, problem.start);
}

}  // namespace
}  // namespace varen::model::detail
