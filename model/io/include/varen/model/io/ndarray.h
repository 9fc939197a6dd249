#pragma once
// A typed n-dimensional array as NumPy stores it: what .npy members, pickled numpy arrays and
// torch tensors are read into before they become Eigen matrices of a model.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace varen {

// Element types the toolkit reads and writes (NumPy `descr` in brackets, little-endian).
enum class DType {
  Bool,     // |b1
  UInt8,    // |u1
  Int32,    // <i4
  Int64,    // <i8
  Float32,  // <f4
  Float64,  // <f8
  Unicode,  // <U{n}: UTF-32 code units, `unicode_length` per element
};

// Bytes per element of `dtype`; a Unicode element holds `unicode_length` UTF-32 code units.
int dtype_item_size(DType dtype, int unicode_length);

struct NdArray {
  DType dtype = DType::Float64;
  int unicode_length = 0;           // Characters per element, Unicode only.
  std::vector<std::int64_t> shape;  // Empty for a scalar.
  std::vector<unsigned char> data;  // Elements in C (row-major) order, little-endian.

  std::int64_t size() const;       // Number of elements (1 for a scalar).
  int item_size() const;           // Bytes per element.
  std::string shape_text() const;  // "(13873, 3)".

  // Element i (C order) converted to double; Unicode throws varen::Error.
  double value(std::int64_t i) const;
  // All elements converted to double / int64, in C order. `key` and `file` name the array in errors.
  std::vector<double> to_doubles(const std::string& file = "", const std::string& key = "") const;
  std::vector<std::int64_t> to_ints(const std::string& file = "", const std::string& key = "") const;
  // Element i of a Unicode array as UTF-8, trailing NULs removed.
  std::string string_at(std::int64_t i) const;

  // A 2-D (or 1-D as a column) numeric array as a dense matrix; throws varen::Error naming
  // file and key when the array has another rank or contains NaN/infinite values.
  Eigen::MatrixXd to_matrix(const std::string& file = "", const std::string& key = "") const;

  // Builders: the matrix is stored in C order with the given dtype.
  static NdArray from_matrix(const Eigen::MatrixXd& matrix, DType dtype = DType::Float64);
  static NdArray from_ints(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape,
                           DType dtype = DType::Int64);
  static NdArray from_string(const std::string& utf8);
  // A Unicode array of `values` with the given shape (a 1-D array of values.size() when empty);
  // the element length is the longest value's length in code points (at least 1, as NumPy does).
  static NdArray from_strings(const std::vector<std::string>& utf8, std::vector<std::int64_t> shape = {});
  // All elements of a Unicode array as UTF-8; throws varen::Error naming file and key otherwise.
  std::vector<std::string> to_strings(const std::string& file = "", const std::string& key = "") const;
};

// The NumPy `descr` of a dtype in little-endian form: "<f8", "|b1", "<U7".
std::string dtype_descr(DType dtype, int unicode_length = 0);

}  // namespace varen
