// The pickle and torch checkpoint writers against the restricted readers: every value they can
// write reads back unchanged, and what they refuse is refused with a message.

#include <gtest/gtest.h>

#include "varen/model/error.h"
#include "varen/model/io/pickle_reader.h"
#include "varen/model/io/pickle_writer.h"
#include "varen/model/io/torch_checkpoint.h"
#include "varen/model/io/torch_checkpoint_writer.h"
#include "varen/model/io/zip_archive.h"

namespace varen::model {
namespace {

PickleValuePtr scalar(PickleKind kind) { return make_pickle_value(kind); }

PickleValuePtr real(double x) {
  auto value = scalar(PickleKind::Float);
  value->real = x;
  return value;
}

PickleValuePtr sequence(PickleKind kind, std::vector<PickleValuePtr> items) {
  auto value = scalar(kind);
  value->items = std::move(items);
  return value;
}

// Values every dtype holds exactly: 0/1 for bool, small integers, and quarters for floats.
NdArray matrix_array(int rows, int cols, DType dtype) {
  const bool floating = dtype == DType::Float32 || dtype == DType::Float64;
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      m(r, c) = dtype == DType::Bool ? (r + c) % 2 : floating ? r * 10.0 - c * 0.25 : r * 10.0 + c;
  return NdArray::from_matrix(m, dtype);
}

void expect_same_array(const NdArray& a, const NdArray& b) {
  EXPECT_EQ(a.dtype, b.dtype);
  EXPECT_EQ(a.shape, b.shape);
  EXPECT_EQ(a.data, b.data);
}

TEST(PickleWriter, PlainValuesReadBackUnchanged) {
  const std::vector<std::int64_t> integers = {0,         1,         255,        256,         65535,     65536,
                                              -1,        -129,      2147483647, -2147483648, 1LL << 31, -(1LL << 40),
                                              1LL << 62, INT64_MIN, INT64_MAX};
  std::vector<PickleValuePtr> items;
  for (const std::int64_t n : integers) items.push_back(make_pickle_int(n));
  auto yes = scalar(PickleKind::Bool);
  yes->boolean = true;
  std::vector<PickleValuePtr> many;  // More than one APPENDS batch.
  for (int i = 0; i < 2500; ++i) many.push_back(make_pickle_int(i));
  for (const PickleDialect dialect : {PickleDialect::Python2Numpy, PickleDialect::TorchSave}) {
    PickleWriteOptions options;
    options.dialect = dialect;
    options.add_storage = [](const NdArray&) { return std::string("0"); };
    const PickleValuePtr root = make_pickle_dict({{"ints", sequence(PickleKind::List, items)},
                                                  {"float", real(-0.1)},
                                                  {"name", make_pickle_string("Pferd \xc3\xa9t\xc3\xa9")},
                                                  {"long", make_pickle_string(std::string(300, 'x'))},
                                                  {"none", scalar(PickleKind::None)},
                                                  {"yes", yes},
                                                  {"pair", sequence(PickleKind::Tuple, {yes, real(2.5)})},
                                                  {"many", sequence(PickleKind::Tuple, many)}});
    const PickleValuePtr back = read_pickle(serialize_pickle(*root, options), "written.pkl");
    ASSERT_EQ(back->kind, PickleKind::Dict);
    EXPECT_EQ(back->string_keys(), root->string_keys());
    const PickleValue& ints = *back->find("ints");
    ASSERT_EQ(ints.items.size(), integers.size());
    for (std::size_t i = 0; i < integers.size(); ++i) EXPECT_EQ(ints.items[i]->integer, integers[i]) << integers[i];
    EXPECT_EQ(back->find("float")->real, -0.1);
    EXPECT_EQ(back->find("name")->text, "Pferd \xc3\xa9t\xc3\xa9");
    EXPECT_EQ(back->find("long")->text.size(), 300u);
    EXPECT_EQ(back->find("none")->kind, PickleKind::None);
    EXPECT_TRUE(back->find("yes")->boolean);
    EXPECT_EQ(back->find("pair")->items[1]->real, 2.5);
    EXPECT_EQ(back->find("many")->items.size(), 2500u);
    EXPECT_EQ(back->find("many")->items[2499]->integer, 2499);
  }
}

TEST(PickleWriter, NumpyArraysAndSparseMatricesReadBackUnchanged) {
  std::vector<std::pair<std::string, PickleValuePtr>> entries;
  const std::vector<DType> dtypes = {DType::Bool,  DType::UInt8,   DType::Int32,
                                     DType::Int64, DType::Float32, DType::Float64};
  for (std::size_t k = 0; k < dtypes.size(); ++k)
    entries.emplace_back("a" + std::to_string(k), make_pickle_array(matrix_array(3, 4, dtypes[k])));
  NdArray cube = matrix_array(6, 2, DType::Float64);
  cube.shape = {2, 3, 2};
  entries.emplace_back("cube", make_pickle_array(cube));
  entries.emplace_back("big", make_pickle_array(matrix_array(40, 10, DType::Float64)));  // > 255 bytes: BINSTRING
  SparseMatrixData sparse;
  sparse.rows = 2;
  sparse.cols = 3;
  sparse.indptr = NdArray::from_ints({0, 1, 1, 3}, {4}, DType::Int32);
  sparse.indices = NdArray::from_ints({1, 0, 1}, {3}, DType::Int32);
  sparse.data = NdArray::from_matrix(Eigen::Vector3d(0.5, -1.0, 2.0));
  sparse.data.shape = {3};
  entries.emplace_back("sparse", make_pickle_sparse(sparse));

  const PickleValuePtr back = read_pickle(serialize_pickle(*make_pickle_dict(entries)), "written.pkl");
  for (const auto& [key, value] : entries) {
    SCOPED_TRACE(key);
    const PickleValue* read = back->find(key);
    ASSERT_NE(read, nullptr);
    ASSERT_EQ(read->kind, value->kind);
    if (value->kind == PickleKind::Array) expect_same_array(*read->array, *value->array);
  }
  const SparseMatrixData& read = *back->find("sparse")->sparse;
  EXPECT_TRUE(read.column_major);
  EXPECT_EQ(read.rows, 2);
  EXPECT_EQ(read.cols, 3);
  expect_same_array(read.indptr, sparse.indptr);
  expect_same_array(read.indices, sparse.indices);
  expect_same_array(read.data, sparse.data);
}

TEST(PickleWriter, RefusesWhatItCannotWrite) {
  const auto message = [](const PickleValue& value, PickleDialect dialect) {
    PickleWriteOptions options;
    options.dialect = dialect;
    options.add_storage = [](const NdArray&) { return std::string("0"); };
    try {
      serialize_pickle(value, options);
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string("written");
  };
  EXPECT_NE(message(*scalar(PickleKind::Set), PickleDialect::Python2Numpy).find("cannot write a set"),
            std::string::npos);
  EXPECT_NE(message(*make_pickle_array(NdArray::from_strings({"a"})), PickleDialect::Python2Numpy).find("unicode"),
            std::string::npos);
  EXPECT_NE(message(*make_pickle_sparse(SparseMatrixData{}), PickleDialect::TorchSave).find("Python 2 dialect"),
            std::string::npos);
  EXPECT_NE(message(*make_pickle_string("\xe2\x82\xac"), PickleDialect::Python2Numpy).find("latin-1"),
            std::string::npos);
  PickleValuePtr deep = make_pickle_int(0);
  for (int i = 0; i < 70; ++i) deep = sequence(PickleKind::List, {deep});
  EXPECT_NE(message(*deep, PickleDialect::Python2Numpy).find("deeper than 64"), std::string::npos);
}

TEST(TorchCheckpointWriter, TensorsReadBackUnchangedFromAlignedStorages) {
  const NdArray weight = matrix_array(6, 5, DType::Float64);
  const NdArray single = matrix_array(2, 3, DType::Float32);
  const NdArray index = matrix_array(1, 4, DType::Int64);
  const PickleValuePtr root = make_pickle_dict(
      {{"Bm", make_pickle_dict({{"0.0.weight", make_pickle_array(weight)}, {"3.0.weight", make_pickle_array(single)}})},
       {"index", make_pickle_array(index)},
       {"step", make_pickle_int(12)}});
  const std::string bytes = serialize_torch_checkpoint(*root, "varen");
  const ZipReader archive(bytes, "varen.pth");
  EXPECT_EQ(archive.members(), (std::vector<std::string>{"varen/data.pkl", "varen/byteorder", "varen/data/0",
                                                         "varen/data/1", "varen/data/2", "varen/version"}));
  EXPECT_EQ(archive.read("varen/version"), "3\n");
  EXPECT_EQ(archive.read("varen/byteorder"), "little");
  // Storage data starts on a 64-byte boundary: find each member's bytes in the archive.
  for (const std::string key : {"0", "1", "2"}) {
    const std::string data = archive.read("varen/data/" + key);
    const std::size_t at = bytes.find(data);
    ASSERT_NE(at, std::string::npos);
    EXPECT_EQ(at % 64, 0u) << key;
  }
  const PickleValuePtr back = read_torch_checkpoint(archive);
  expect_same_array(*back->find("Bm")->find("0.0.weight")->array, weight);
  expect_same_array(*back->find("Bm")->find("3.0.weight")->array, single);
  expect_same_array(*back->find("index")->array, index);
  EXPECT_EQ(back->find("step")->integer, 12);
  EXPECT_EQ(serialize_torch_checkpoint(*root, "varen"), bytes);  // Byte-deterministic.
}

}  // namespace
}  // namespace varen::model
