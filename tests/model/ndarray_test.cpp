#include "varen/model/io/ndarray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "varen/model/error.h"

namespace varen {
namespace {

TEST(NdArray, MatrixRoundTripIsRowMajorForEveryNumericDtype) {
  Eigen::MatrixXd matrix(2, 3);
  matrix << 1, -2, 3, 4, 5, 127;
  for (DType dtype : {DType::Float64, DType::Float32, DType::Int32, DType::Int64}) {
    const NdArray array = NdArray::from_matrix(matrix, dtype);
    EXPECT_EQ(array.shape, (std::vector<std::int64_t>{2, 3}));
    EXPECT_EQ(array.value(1), -2.0);  // element (0, 1) in C order
    EXPECT_EQ(array.value(3), 4.0);   // element (1, 0)
    EXPECT_EQ(array.to_matrix(), matrix);
  }
  const NdArray bytes = NdArray::from_matrix(matrix.cwiseAbs(), DType::UInt8);
  EXPECT_EQ(bytes.to_ints(), (std::vector<std::int64_t>{1, 2, 3, 4, 5, 127}));
  const NdArray flags = NdArray::from_matrix(matrix - Eigen::MatrixXd::Constant(2, 3, 1.0), DType::Bool);
  EXPECT_EQ(flags.to_ints(), (std::vector<std::int64_t>{0, 1, 1, 1, 1, 1}));
}

TEST(NdArray, Float32KeepsItsPrecisionOnly) {
  Eigen::MatrixXd third(1, 1);
  third << 1.0 / 3.0;
  EXPECT_EQ(NdArray::from_matrix(third, DType::Float32).value(0), static_cast<double>(1.0f / 3.0f));
}

TEST(NdArray, IntsKeepFullInt64Range) {
  const std::vector<std::int64_t> values = {std::numeric_limits<std::int64_t>::min(), -1, 0, (1ll << 53) + 1,
                                            std::numeric_limits<std::int64_t>::max()};
  const NdArray array = NdArray::from_ints(values, {5});
  EXPECT_EQ(array.to_ints(), values);
  EXPECT_EQ(array.shape_text(), "(5,)");
}

TEST(NdArray, FromIntsRefusesValuesOutsideTheDtype) {
  EXPECT_THROW(NdArray::from_ints({1ll << 40}, {1}, DType::Int32), Error);
  EXPECT_THROW(NdArray::from_ints({256}, {1}, DType::UInt8), Error);
  EXPECT_THROW(NdArray::from_ints({1, 2, 3}, {2}, DType::Int64), Error);
}

TEST(NdArray, ToIntsAcceptsIntegralFloatsAndRefusesFractions) {
  Eigen::MatrixXd integral(1, 2);
  integral << 3, -4;
  EXPECT_EQ(NdArray::from_matrix(integral).to_ints(), (std::vector<std::int64_t>{3, -4}));
  Eigen::MatrixXd fraction(1, 2);
  fraction << 3, 0.5;
  try {
    NdArray::from_matrix(fraction).to_ints("m.npz", "f");
    FAIL() << "a fraction became an integer";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("m.npz: key 'f'"), std::string::npos) << error.what();
  }
}

TEST(NdArray, ToMatrixRefusesNaNAndWrongRankNamingFileAndKey) {
  Eigen::MatrixXd bad(2, 2);
  bad << 1, 2, std::nan(""), 4;
  try {
    NdArray::from_matrix(bad).to_matrix("model.npz", "v_template");
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("model.npz: key 'v_template'"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("NaN"), std::string::npos);
  }
  NdArray cube = NdArray::from_ints(std::vector<std::int64_t>(8, 1), {2, 2, 2});
  EXPECT_THROW(cube.to_matrix("model.npz", "f"), Error);
  NdArray column = NdArray::from_ints({1, 2, 3}, {3});
  EXPECT_EQ(column.to_matrix(), Eigen::Vector3d(1, 2, 3));
}

TEST(NdArray, UnicodeStringsRoundTripThroughUtf32) {
  const std::vector<std::string> names = {"Pelvis", "", "\xce\xa9mega", "horse\xf0\x9f\x90\x8e"};
  const NdArray array = NdArray::from_strings(names);
  EXPECT_EQ(array.dtype, DType::Unicode);
  EXPECT_EQ(array.unicode_length, 6);  // "Pelvis" and "horse" + one astral code point
  EXPECT_EQ(array.item_size(), 24);
  EXPECT_EQ(array.to_strings(), names);
  EXPECT_EQ(dtype_descr(array.dtype, array.unicode_length), "<U6");

  const NdArray scalar = NdArray::from_string("{\"a\": 1}");
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.size(), 1);
  EXPECT_EQ(scalar.string_at(0), "{\"a\": 1}");
  EXPECT_EQ(NdArray::from_string("").unicode_length, 1);  // NumPy's dtype for '' is <U1
}

TEST(NdArray, InvalidUtf8AndNumericUseOfStringsAreErrors) {
  EXPECT_THROW(NdArray::from_string("\xff"), Error);
  EXPECT_THROW(NdArray::from_string("\xe2\x82"), Error);
  EXPECT_THROW(NdArray::from_string("abc").to_doubles("x.npz", "meta"), Error);
  EXPECT_THROW(NdArray::from_ints({1}, {1}).to_strings("x.npz", "names"), Error);
}

}  // namespace
}  // namespace varen
