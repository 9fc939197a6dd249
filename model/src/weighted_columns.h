#pragma once
// y += sum_n weights[n] * A.col(columns[n]): the product of the model's dense linear maps
// (shapedirs, posedirs, the muscle decoders) with a vector whose zero entries are skipped.
// Not installed: the model's own evaluation uses it.
//
// The loop is compiled twice: for AVX2 with FMA, taken at run time when the CPU has both, and
// for the compiler's baseline (SSE2 on x86-64), which the build targets so that one binary runs
// on every machine. The two round differently (FMA skips a rounding), so results agree to a few
// ulps between machines; on one machine they do not depend on the thread count or the call.

#include <Eigen/Core>
#include <vector>

namespace varen::model::detail {

// The nonzero entries of a vector: column indices and their weights, in increasing order.
struct NonzeroEntries {
  std::vector<int> columns;
  std::vector<double> weights;
  void assign(const Eigen::Ref<const Eigen::VectorXd>& vector);
};

// y[0 .. rows) += sum_n weights[n] * A(0 .. rows, columns[n]) for a column-major A whose column c
// starts at a + c * column_stride. y must not overlap A.
void add_weighted_columns(const double* a, Eigen::Index rows, Eigen::Index column_stride,
                          const NonzeroEntries& entries, double* y);

// y += matrix * vector for a column-major matrix or a view of its rows (any outer stride), the
// zero entries of vector skipped. y has matrix.rows() entries.
void add_matrix_vector_product(const Eigen::Ref<const Eigen::MatrixXd>& matrix,
                               const Eigen::Ref<const Eigen::VectorXd>& vector, Eigen::VectorXd& y);

// The two builds of add_weighted_columns, for tests that compare them. The AVX2 one may only be
// called when cpu_has_avx2_fma() is true.
void add_weighted_columns_baseline(const double* a, Eigen::Index rows, Eigen::Index column_stride,
                                   const NonzeroEntries& entries, double* y);
void add_weighted_columns_avx2_fma(const double* a, Eigen::Index rows, Eigen::Index column_stride,
                                   const NonzeroEntries& entries, double* y);
bool cpu_has_avx2_fma();

}  // namespace varen::model::detail
