#include "varen/model/io/npy.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <limits>

#include "varen/model/error.h"

namespace varen {
namespace {

// '=' and '|' mean the writer's native order; every platform the toolkit builds on is
// little-endian, which is also what NumPy writes as '<'.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .npy reader assumes a little-endian host");

const char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kAlignment = 64;

struct Header {
  std::string descr;  // the literal text when it is not a plain string (structured dtypes)
  bool descr_is_string = false;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
  bool has_descr = false, has_fortran_order = false, has_shape = false;
};

// A reader for the small Python literal NumPy writes as the header: a dict of strings, bools
// and tuples of ints. Anything else is reported with its position.
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& file, const std::string& key)
      : text_(text), file_(file), key_(key) {}

  Header parse() {
    Header header;
    skip_space();
    expect('{');
    skip_space();
    while (peek() != '}') {
      const std::string name = parse_string();
      skip_space();
      expect(':');
      skip_space();
      if (name == "descr") {
        header.has_descr = true;
        header.descr_is_string = peek() == '\'' || peek() == '"';
        header.descr = header.descr_is_string ? parse_string() : raw_literal();
      } else if (name == "fortran_order") {
        header.has_fortran_order = true;
        header.fortran_order = parse_bool();
      } else if (name == "shape") {
        header.has_shape = true;
        header.shape = parse_shape();
      } else {
        raw_literal();  // keys NumPy may add in later versions are not ours to interpret
      }
      skip_space();
      if (peek() == ',') {
        ++at_;
        skip_space();
      } else if (peek() != '}') {
        fail("expected ',' or '}'");
      }
    }
    if (!header.has_descr || !header.has_fortran_order || !header.has_shape)
      fail("the header dict needs the keys 'descr', 'fortran_order' and 'shape'");
    return header;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const std::string message =
        "bad .npy header at character " + std::to_string(at_) + ": " + what + " in \"" + text_ + "\"";
    throw key_.empty() ? file_error(file_, message) : key_error(file_, key_, message);
  }
  char peek() const {
    if (at_ >= text_.size()) fail("unexpected end");
    return text_[at_];
  }
  void skip_space() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) ++at_;
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++at_;
  }
  std::string parse_string() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail("expected a quoted string");
    ++at_;
    std::string out;
    while (peek() != quote) {
      if (text_[at_] == '\\') ++at_;
      out += peek();
      ++at_;
    }
    ++at_;
    return out;
  }
  bool parse_bool() {
    for (const bool value : {true, false}) {
      const std::string word = value ? "True" : "False";
      if (text_.compare(at_, word.size(), word) == 0) {
        at_ += word.size();
        return value;
      }
    }
    fail("expected True or False");
  }
  std::int64_t parse_int() {
    if (!std::isdigit(static_cast<unsigned char>(peek()))) fail("expected a non-negative integer");
    std::int64_t value = 0;
    while (at_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[at_]))) {
      const int digit = text_[at_++] - '0';
      if (value > (std::numeric_limits<std::int64_t>::max() - digit) / 10) fail("dimension too large");
      value = value * 10 + digit;
    }
    if (at_ < text_.size() && text_[at_] == 'L') ++at_;  // Python 2 long literal
    return value;
  }
  std::vector<std::int64_t> parse_shape() {
    std::vector<std::int64_t> shape;
    expect('(');
    skip_space();
    while (peek() != ')') {
      shape.push_back(parse_int());
      skip_space();
      if (peek() == ',') {
        ++at_;
        skip_space();
      } else if (peek() != ')') {
        fail("expected ',' or ')' in the shape");
      }
    }
    ++at_;
    return shape;
  }
  // The text of a value we do not interpret: up to the ',' or '}' that ends it at depth 0.
  std::string raw_literal() {
    const size_t begin = at_;
    int depth = 0;
    while (true) {
      const char c = peek();
      if (c == '\'' || c == '"') {
        parse_string();
        continue;
      }
      if (depth == 0 && (c == ',' || c == '}')) break;
      if (c == '(' || c == '[' || c == '{') ++depth;
      if (c == ')' || c == ']' || c == '}') --depth;
      ++at_;
    }
    std::string literal = text_.substr(begin, at_ - begin);
    while (!literal.empty() && std::isspace(static_cast<unsigned char>(literal.back()))) literal.pop_back();
    return literal;
  }

  const std::string& text_;
  const std::string& file_;
  const std::string& key_;
  size_t at_ = 0;
};

Error npy_error(const std::string& file, const std::string& key, const std::string& message) {
  return key.empty() ? file_error(file, message) : key_error(file, key, message);
}

struct ParsedDescr {
  DType dtype;
  int unicode_length = 0;
  bool big_endian = false;
  int swap_width = 1;  // bytes per unit to reverse when big-endian
};

ParsedDescr parse_descr(const Header& header, const std::string& file, const std::string& key) {
  const std::string supported = " (supported: <f4 <f8 <i4 <i8 |b1 |u1 <U{n}, any byte order)";
  if (!header.descr_is_string) throw npy_error(file, key, "unsupported dtype " + header.descr + supported);
  const std::string& descr = header.descr;
  ParsedDescr parsed{DType::Float64};
  std::string body = descr;
  if (!body.empty() && std::strchr("<>=|", body[0])) {
    parsed.big_endian = body[0] == '>';
    body = body.substr(1);
  }
  if (body == "f4") {
    parsed.dtype = DType::Float32, parsed.swap_width = 4;
  } else if (body == "f8") {
    parsed.dtype = DType::Float64, parsed.swap_width = 8;
  } else if (body == "i4") {
    parsed.dtype = DType::Int32, parsed.swap_width = 4;
  } else if (body == "i8") {
    parsed.dtype = DType::Int64, parsed.swap_width = 8;
  } else if (body == "b1") {
    parsed.dtype = DType::Bool;
  } else if (body == "u1") {
    parsed.dtype = DType::UInt8;
  } else if (body.size() >= 2 && body[0] == 'U' && body.size() <= 8 &&
             std::all_of(body.begin() + 1, body.end(),
                         [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    parsed.dtype = DType::Unicode, parsed.swap_width = 4;
    parsed.unicode_length = std::stoi(body.substr(1));
  } else {
    throw npy_error(file, key, "unsupported dtype '" + descr + "'" + supported);
  }
  return parsed;
}

// Fortran order stores the first index fastest; walk the C-order output and the matching
// Fortran offset together.
std::vector<unsigned char> fortran_to_c(const std::vector<unsigned char>& in, const std::vector<std::int64_t>& shape,
                                        int item) {
  const size_t rank = shape.size();
  std::vector<std::int64_t> stride(rank, 1);
  for (size_t k = 1; k < rank; ++k) stride[k] = stride[k - 1] * shape[k - 1];
  std::vector<unsigned char> out(in.size());
  std::vector<std::int64_t> index(rank, 0);
  const size_t count = item == 0 ? 0 : in.size() / item;
  std::int64_t offset = 0;
  for (size_t c = 0; c < count; ++c) {
    std::memcpy(out.data() + c * item, in.data() + offset * item, item);
    for (size_t k = rank; k-- > 0;) {
      if (++index[k] < shape[k]) {
        offset += stride[k];
        break;
      }
      offset -= stride[k] * (shape[k] - 1);
      index[k] = 0;
    }
  }
  return out;
}

}  // namespace

NdArray parse_npy(const std::string& bytes, const std::string& file, const std::string& key) {
  if (bytes.size() < kMagicSize + 4 || bytes.compare(0, kMagicSize, kMagic, kMagicSize) != 0)
    throw npy_error(file, key, "not a .npy array (bad magic or too short)");
  const int major = static_cast<unsigned char>(bytes[6]);
  const int minor = static_cast<unsigned char>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0)
    throw npy_error(file, key,
                    ".npy format version " + std::to_string(major) + "." + std::to_string(minor) +
                        " is not supported (1.0, 2.0, 3.0)");
  size_t header_start = 10;
  std::uint64_t header_length = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  if (major >= 2) {
    if (bytes.size() < 12) throw npy_error(file, key, "truncated .npy header");
    header_start = 12;
    header_length = 0;
    for (int b = 3; b >= 0; --b) header_length = (header_length << 8) | static_cast<unsigned char>(bytes[8 + b]);
  }
  if (header_length > bytes.size() - header_start)
    throw npy_error(file, key,
                    "truncated .npy header (" + std::to_string(header_length) + " bytes declared, " +
                        std::to_string(bytes.size() - header_start) + " present)");
  const std::string text = bytes.substr(header_start, header_length);
  const Header header = HeaderParser(text, file, key).parse();
  const ParsedDescr descr = parse_descr(header, file, key);

  NdArray array;
  array.dtype = descr.dtype;
  array.unicode_length = descr.unicode_length;
  array.shape = header.shape;
  const std::uint64_t item = array.item_size();
  const size_t data_start = header_start + header_length;
  const std::uint64_t available = bytes.size() - data_start;
  std::uint64_t count = 1;
  for (std::int64_t extent : array.shape) {
    const auto e = static_cast<std::uint64_t>(extent);
    if (e != 0 && count > std::numeric_limits<std::uint64_t>::max() / e / std::max<std::uint64_t>(item, 1))
      throw npy_error(file, key, "shape " + array.shape_text() + " is too large");
    count *= e;
  }
  if (count * item != available)
    throw npy_error(file, key,
                    "shape " + array.shape_text() + " of dtype '" + header.descr + "' needs " +
                        std::to_string(count * item) + " bytes of data, the array holds " + std::to_string(available) +
                        (count * item > available ? " (truncated)" : ""));
  array.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data_start), bytes.end());
  if (descr.big_endian && descr.swap_width > 1)
    for (size_t at = 0; at < array.data.size(); at += descr.swap_width)
      std::reverse(array.data.begin() + at, array.data.begin() + at + descr.swap_width);
  if (header.fortran_order && array.shape.size() > 1)
    array.data = fortran_to_c(array.data, array.shape, static_cast<int>(item));
  return array;
}

std::string serialize_npy(const NdArray& array) {
  if (array.data.size() != static_cast<std::uint64_t>(array.size()) * array.item_size())
    throw Error("serialize_npy: " + std::to_string(array.data.size()) + " data bytes do not match shape " +
                array.shape_text() + " of dtype " + dtype_descr(array.dtype, array.unicode_length));
  for (std::int64_t extent : array.shape)
    if (extent < 0) throw Error("serialize_npy: negative dimension in shape " + array.shape_text());
  std::string header = "{'descr': '" + dtype_descr(array.dtype, array.unicode_length) +
                       "', 'fortran_order': False, 'shape': " + array.shape_text() + ", }";
  const bool long_header = header.size() + 1 + 10 + kAlignment > 0xFFFF;
  const size_t prefix = long_header ? 12 : 10;
  header.append((kAlignment - (prefix + header.size() + 1) % kAlignment) % kAlignment, ' ');
  header += '\n';

  std::string out(kMagic, kMagicSize);
  out += static_cast<char>(long_header ? 2 : 1);
  out += '\0';
  const size_t length_bytes = long_header ? 4 : 2;
  for (size_t b = 0; b < length_bytes; ++b) out += static_cast<char>((header.size() >> (8 * b)) & 0xFF);
  out += header;
  out.append(reinterpret_cast<const char*>(array.data.data()), array.data.size());
  return out;
}

}  // namespace varen
