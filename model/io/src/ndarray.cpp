#include "varen/model/io/ndarray.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "varen/model/error.h"

namespace varen {
namespace {

// Elements are little-endian in `data`; assembling them byte by byte keeps the code correct on
// any host instead of relying on memcpy matching the file's byte order.
std::uint64_t load_le(const unsigned char* p, int bytes) {
  std::uint64_t value = 0;
  for (int b = bytes - 1; b >= 0; --b) value = (value << 8) | p[b];
  return value;
}

void store_le(unsigned char* p, std::uint64_t value, int bytes) {
  for (int b = 0; b < bytes; ++b) p[b] = static_cast<unsigned char>(value >> (8 * b));
}

Error array_error(const std::string& file, const std::string& key, const std::string& message) {
  return key.empty() ? file_error(file, message) : key_error(file, key, message);
}

void append_utf8(std::string& out, std::uint32_t code) {
  if (code < 0x80) {
    out += static_cast<char>(code);
  } else if (code < 0x800) {
    out += static_cast<char>(0xC0 | (code >> 6));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else if (code < 0x10000) {
    out += static_cast<char>(0xE0 | (code >> 12));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (code >> 18));
    out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

std::vector<std::uint32_t> decode_utf8(const std::string& text) {
  std::vector<std::uint32_t> codes;
  size_t i = 0;
  while (i < text.size()) {
    const auto lead = static_cast<unsigned char>(text[i]);
    int extra = 0;
    std::uint32_t code = 0;
    if (lead < 0x80) {
      code = lead;
    } else if ((lead & 0xE0) == 0xC0) {
      extra = 1, code = lead & 0x1F;
    } else if ((lead & 0xF0) == 0xE0) {
      extra = 2, code = lead & 0x0F;
    } else if ((lead & 0xF8) == 0xF0) {
      extra = 3, code = lead & 0x07;
    } else {
      throw Error("invalid UTF-8 in string \"" + text + "\"");
    }
    for (int k = 1; k <= extra; ++k) {
      if (i + k >= text.size()) throw Error("truncated UTF-8 sequence in string \"" + text + "\"");
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) throw Error("invalid UTF-8 in string \"" + text + "\"");
      code = (code << 6) | (next & 0x3F);
    }
    codes.push_back(code);
    i += extra + 1;
  }
  return codes;
}

}  // namespace

std::string dtype_descr(DType dtype, int unicode_length) {
  switch (dtype) {
    case DType::Bool:
      return "|b1";
    case DType::UInt8:
      return "|u1";
    case DType::Int32:
      return "<i4";
    case DType::Int64:
      return "<i8";
    case DType::Float32:
      return "<f4";
    case DType::Float64:
      return "<f8";
    case DType::Unicode:
      return "<U" + std::to_string(unicode_length);
  }
  return "?";
}

std::int64_t NdArray::size() const {
  std::int64_t count = 1;
  for (std::int64_t extent : shape) count *= extent;
  return count;
}

int dtype_item_size(DType dtype, int unicode_length) {
  switch (dtype) {
    case DType::Bool:
    case DType::UInt8:
      return 1;
    case DType::Int32:
    case DType::Float32:
      return 4;
    case DType::Int64:
    case DType::Float64:
      return 8;
    case DType::Unicode:
      return 4 * unicode_length;
  }
  return 0;
}

int NdArray::item_size() const { return dtype_item_size(dtype, unicode_length); }

std::string NdArray::shape_text() const {
  std::string text = "(";
  for (size_t k = 0; k < shape.size(); ++k) text += (k ? ", " : "") + std::to_string(shape[k]);
  if (shape.size() == 1) text += ",";
  return text + ")";
}

double NdArray::value(std::int64_t i) const {
  if (i < 0 || i >= size())
    throw Error("array element " + std::to_string(i) + " outside an array of shape " + shape_text());
  const unsigned char* p = data.data() + i * item_size();
  switch (dtype) {
    case DType::Bool:
      return p[0] != 0 ? 1.0 : 0.0;
    case DType::UInt8:
      return p[0];
    case DType::Int32:
      return static_cast<std::int32_t>(static_cast<std::uint32_t>(load_le(p, 4)));
    case DType::Int64:
      return static_cast<double>(static_cast<std::int64_t>(load_le(p, 8)));
    case DType::Float32: {
      const auto bits = static_cast<std::uint32_t>(load_le(p, 4));
      float f;
      std::memcpy(&f, &bits, 4);
      return f;
    }
    case DType::Float64: {
      const std::uint64_t bits = load_le(p, 8);
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
    case DType::Unicode:
      break;
  }
  throw Error("a unicode array of shape " + shape_text() + " has no numeric value");
}

std::vector<double> NdArray::to_doubles(const std::string& file, const std::string& key) const {
  if (dtype == DType::Unicode)
    throw array_error(file, key, "expected a numeric array, got dtype " + dtype_descr(dtype, unicode_length));
  const std::int64_t n = size();
  std::vector<double> values(static_cast<size_t>(n));
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  // The common case of model files; the element-wise path below is ~10x slower on 10^7 values.
  if (dtype == DType::Float64) {
    std::memcpy(values.data(), data.data(), values.size() * sizeof(double));
    return values;
  }
#endif
  for (std::int64_t i = 0; i < n; ++i) values[static_cast<size_t>(i)] = value(i);
  return values;
}

std::vector<std::int64_t> NdArray::to_ints(const std::string& file, const std::string& key) const {
  if (dtype == DType::Unicode)
    throw array_error(file, key, "expected an integer array, got dtype " + dtype_descr(dtype, unicode_length));
  const std::int64_t n = size();
  std::vector<std::int64_t> values(static_cast<size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    if (dtype == DType::Int64) {
      values[static_cast<size_t>(i)] = static_cast<std::int64_t>(load_le(data.data() + 8 * i, 8));
      continue;
    }
    const double v = value(i);
    // Float arrays holding exact integers (old pickles store faces as float) are accepted.
    if (!(std::floor(v) == v) || std::fabs(v) > 9.007199254740992e15)
      throw array_error(file, key, "expected integers, element " + std::to_string(i) + " is " + std::to_string(v));
    values[static_cast<size_t>(i)] = static_cast<std::int64_t>(v);
  }
  return values;
}

std::string NdArray::string_at(std::int64_t i) const {
  if (dtype != DType::Unicode) throw Error("expected a unicode array, got dtype " + dtype_descr(dtype));
  if (i < 0 || i >= size())
    throw Error("array element " + std::to_string(i) + " outside an array of shape " + shape_text());
  const unsigned char* p = data.data() + i * item_size();
  int length = unicode_length;
  while (length > 0 && load_le(p + 4 * (length - 1), 4) == 0) --length;
  std::string out;
  for (int c = 0; c < length; ++c) {
    const auto code = static_cast<std::uint32_t>(load_le(p + 4 * c, 4));
    if (code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
      throw Error("invalid unicode code point " + std::to_string(code) + " in array element " + std::to_string(i));
    append_utf8(out, code);
  }
  return out;
}

std::vector<std::string> NdArray::to_strings(const std::string& file, const std::string& key) const {
  if (dtype != DType::Unicode)
    throw array_error(file, key, "expected a unicode string array, got dtype " + dtype_descr(dtype));
  std::vector<std::string> values;
  values.reserve(static_cast<size_t>(size()));
  try {
    for (std::int64_t i = 0; i < size(); ++i) values.push_back(string_at(i));
  } catch (const Error& error) {
    throw array_error(file, key, error.what());
  }
  return values;
}

Eigen::MatrixXd NdArray::to_matrix(const std::string& file, const std::string& key) const {
  if (shape.size() != 1 && shape.size() != 2)
    throw array_error(file, key, "expected a 1-D or 2-D array, got shape " + shape_text());
  const std::vector<double> values = to_doubles(file, key);
  const Eigen::Index rows = shape[0];
  const Eigen::Index cols = shape.size() == 2 ? shape[1] : 1;
  Eigen::MatrixXd matrix(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) {
      const double v = values[static_cast<size_t>(r * cols + c)];
      if (!std::isfinite(v))
        throw array_error(file, key, "contains NaN or infinite values (element " + std::to_string(r * cols + c) + ")");
      matrix(r, c) = v;
    }
  return matrix;
}

NdArray NdArray::from_matrix(const Eigen::MatrixXd& matrix, DType dtype) {
  if (dtype == DType::Unicode) throw Error("NdArray::from_matrix: a matrix cannot become a unicode array");
  NdArray array;
  array.dtype = dtype;
  array.shape = {matrix.rows(), matrix.cols()};
  const int item = array.item_size();
  array.data.resize(static_cast<size_t>(matrix.size()) * item);
  unsigned char* p = array.data.data();
  for (Eigen::Index r = 0; r < matrix.rows(); ++r)
    for (Eigen::Index c = 0; c < matrix.cols(); ++c, p += item) {
      const double v = matrix(r, c);
      const bool integral = dtype != DType::Float32 && dtype != DType::Float64;
      if (integral && !(std::isfinite(v) && std::fabs(v) < 9.2e18))
        throw Error("NdArray::from_matrix: value " + std::to_string(v) + " does not fit dtype " + dtype_descr(dtype));
      switch (dtype) {
        case DType::Bool:
          p[0] = v != 0.0 ? 1 : 0;
          break;
        case DType::UInt8:
          p[0] = static_cast<unsigned char>(v);
          break;
        case DType::Int32:
          store_le(p, static_cast<std::uint32_t>(static_cast<std::int32_t>(v)), 4);
          break;
        case DType::Int64:
          store_le(p, static_cast<std::uint64_t>(static_cast<std::int64_t>(v)), 8);
          break;
        case DType::Float32: {
          const float f = static_cast<float>(v);
          std::uint32_t bits;
          std::memcpy(&bits, &f, 4);
          store_le(p, bits, 4);
          break;
        }
        case DType::Float64: {
          std::uint64_t bits;
          std::memcpy(&bits, &v, 8);
          store_le(p, bits, 8);
          break;
        }
        case DType::Unicode:
          break;
      }
    }
  return array;
}

NdArray NdArray::from_ints(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape, DType dtype) {
  NdArray array;
  array.dtype = dtype;
  array.shape = std::move(shape);
  if (dtype == DType::Unicode || dtype == DType::Float32 || dtype == DType::Float64)
    throw Error("NdArray::from_ints: dtype " + dtype_descr(dtype) + " is not an integer dtype");
  if (array.size() != static_cast<std::int64_t>(values.size()))
    throw Error("NdArray::from_ints: " + std::to_string(values.size()) + " values do not fill shape " +
                array.shape_text());
  const int item = array.item_size();
  array.data.resize(values.size() * item);
  for (size_t i = 0; i < values.size(); ++i) {
    const std::int64_t v = values[i];
    const bool fits = dtype == DType::Int64 ||
                      (dtype == DType::Int32 && v >= std::numeric_limits<std::int32_t>::min() &&
                       v <= std::numeric_limits<std::int32_t>::max()) ||
                      (dtype == DType::UInt8 && v >= 0 && v <= 255) || (dtype == DType::Bool && (v == 0 || v == 1));
    if (!fits)
      throw Error("NdArray::from_ints: value " + std::to_string(v) + " does not fit dtype " + dtype_descr(dtype));
    store_le(array.data.data() + i * item, static_cast<std::uint64_t>(v), item);
  }
  return array;
}

NdArray NdArray::from_string(const std::string& utf8) {
  NdArray array = from_strings({utf8}, {1});
  array.shape.clear();
  return array;
}

NdArray NdArray::from_strings(const std::vector<std::string>& utf8, std::vector<std::int64_t> shape) {
  std::vector<std::vector<std::uint32_t>> codes;
  codes.reserve(utf8.size());
  size_t longest = 1;
  for (const std::string& text : utf8) {
    codes.push_back(decode_utf8(text));
    longest = std::max(longest, codes.back().size());
  }
  NdArray array;
  array.dtype = DType::Unicode;
  array.unicode_length = static_cast<int>(longest);
  array.shape = shape.empty() ? std::vector<std::int64_t>{static_cast<std::int64_t>(utf8.size())} : std::move(shape);
  if (array.size() != static_cast<std::int64_t>(utf8.size()))
    throw Error("NdArray::from_strings: " + std::to_string(utf8.size()) + " strings do not fill shape " +
                array.shape_text());
  const int item = array.item_size();
  array.data.assign(utf8.size() * item, 0);
  for (size_t i = 0; i < codes.size(); ++i)
    for (size_t c = 0; c < codes[i].size(); ++c) store_le(array.data.data() + i * item + 4 * c, codes[i][c], 4);
  return array;
}

}  // namespace varen
