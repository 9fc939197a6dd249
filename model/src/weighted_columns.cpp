#include "weighted_columns.h"

#include <cassert>

namespace varen::model::detail {

void NonzeroEntries::assign(const Eigen::Ref<const Eigen::VectorXd>& vector) {
  columns.clear();
  weights.clear();
  for (Eigen::Index c = 0; c < vector.size(); ++c) {
    if (vector[c] == 0.0) continue;
    columns.push_back(static_cast<int>(c));
    weights.push_back(vector[c]);
  }
}

namespace {

// Four columns per pass over y: y stays in L1/L2 while the columns stream from memory once. Plain
// loops rather than Eigen, so that each caller's target attribute vectorises them; always_inline
// puts one copy into each build.
__attribute__((always_inline)) inline void weighted_columns_loop(const double* a, Eigen::Index rows,
                                                                 Eigen::Index stride, const int* columns,
                                                                 const double* weights, size_t count,
                                                                 double* __restrict y) {
  size_t n = 0;
  for (; n + 4 <= count; n += 4) {
    const double* __restrict c0 = a + columns[n] * stride;
    const double* __restrict c1 = a + columns[n + 1] * stride;
    const double* __restrict c2 = a + columns[n + 2] * stride;
    const double* __restrict c3 = a + columns[n + 3] * stride;
    const double w0 = weights[n], w1 = weights[n + 1], w2 = weights[n + 2], w3 = weights[n + 3];
    for (Eigen::Index r = 0; r < rows; ++r) y[r] += w0 * c0[r] + w1 * c1[r] + w2 * c2[r] + w3 * c3[r];
  }
  for (; n < count; ++n) {
    const double* __restrict c = a + columns[n] * stride;
    const double w = weights[n];
    for (Eigen::Index r = 0; r < rows; ++r) y[r] += w * c[r];
  }
}

}  // namespace

void add_weighted_columns_baseline(const double* a, Eigen::Index rows, Eigen::Index column_stride,
                                   const NonzeroEntries& entries, double* y) {
  weighted_columns_loop(a, rows, column_stride, entries.columns.data(), entries.weights.data(),
                        entries.columns.size(), y);
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) void add_weighted_columns_avx2_fma(const double* a, Eigen::Index rows,
                                                                       Eigen::Index column_stride,
                                                                       const NonzeroEntries& entries, double* y) {
  weighted_columns_loop(a, rows, column_stride, entries.columns.data(), entries.weights.data(),
                        entries.columns.size(), y);
}

bool cpu_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#else
void add_weighted_columns_avx2_fma(const double* a, Eigen::Index rows, Eigen::Index column_stride,
                                   const NonzeroEntries& entries, double* y) {
  add_weighted_columns_baseline(a, rows, column_stride, entries, y);
}

bool cpu_has_avx2_fma() { return false; }
#endif

void add_weighted_columns(const double* a, Eigen::Index rows, Eigen::Index column_stride,
                          const NonzeroEntries& entries, double* y) {
  assert(entries.columns.size() == entries.weights.size());
  if (cpu_has_avx2_fma())
    add_weighted_columns_avx2_fma(a, rows, column_stride, entries, y);
  else
    add_weighted_columns_baseline(a, rows, column_stride, entries, y);
}

void add_matrix_vector_product(const Eigen::Ref<const Eigen::MatrixXd>& matrix,
                               const Eigen::Ref<const Eigen::VectorXd>& vector, Eigen::VectorXd& y) {
  assert(matrix.cols() == vector.size() && matrix.rows() == y.size());
  thread_local NonzeroEntries entries;
  entries.assign(vector);
  add_weighted_columns(matrix.data(), matrix.rows(), matrix.outerStride(), entries, y.data());
}

}  // namespace varen::model::detail
