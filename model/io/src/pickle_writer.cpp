#include "varen/model/io/pickle_writer.h"

#include <cstring>
#include <limits>

#include "varen/model/error.h"

namespace varen::model {
namespace {

// Protocol 2 opcodes (Lib/pickletools.py names).
constexpr char kProto = '\x80';
constexpr char kStop = '.';
constexpr char kMark = '(';
constexpr char kNone = 'N';
constexpr char kNewTrue = '\x88';
constexpr char kNewFalse = '\x89';
constexpr char kBinInt = 'J';
constexpr char kBinInt1 = 'K';
constexpr char kBinInt2 = 'M';
constexpr char kLong1 = '\x8a';
constexpr char kBinFloat = 'G';
constexpr char kShortBinString = 'U';
constexpr char kBinString = 'T';
constexpr char kBinUnicode = 'X';
constexpr char kEmptyTuple = ')';
constexpr char kTuple = 't';
constexpr char kTuple1 = '\x85';
constexpr char kTuple2 = '\x86';
constexpr char kTuple3 = '\x87';
constexpr char kEmptyList = ']';
constexpr char kAppends = 'e';
constexpr char kEmptyDict = '}';
constexpr char kSetItems = 'u';
constexpr char kGlobal = 'c';
constexpr char kReduce = 'R';
constexpr char kNewObj = '\x81';
constexpr char kBuild = 'b';
constexpr char kBinPersId = 'Q';

// CPython's pickler batches APPENDS and SETITEMS by this many items.
constexpr std::size_t kBatchSize = 1000;
constexpr int kMaxDepth = 64;

struct NumpyType {
  const char* name;  // numpy.dtype's first argument, e.g. "f8".
  char order;        // The byte order of its state: '<' or '|' (single bytes).
  const char* torch_storage;
};

NumpyType numpy_type(DType dtype) {
  switch (dtype) {
    case DType::Bool:
      return {"b1", '|', "BoolStorage"};
    case DType::UInt8:
      return {"u1", '|', "ByteStorage"};
    case DType::Int32:
      return {"i4", '<', "IntStorage"};
    case DType::Int64:
      return {"i8", '<', "LongStorage"};
    case DType::Float32:
      return {"f4", '<', "FloatStorage"};
    case DType::Float64:
      return {"f8", '<', "DoubleStorage"};
    case DType::Unicode:
      break;
  }
  throw Error("pickle writer: unicode arrays cannot be written (use Python strings)");
}

class PickleWriter {
 public:
  explicit PickleWriter(const PickleWriteOptions& options) : options_(options) {
    if (options_.dialect == PickleDialect::TorchSave && !options_.add_storage)
      throw Error("pickle writer: the TorchSave dialect needs add_storage");
  }

  std::string finish(const PickleValue& root) {
    out_ += kProto;
    out_ += '\x02';
    value(root, 1);
    out_ += kStop;
    return std::move(out_);
  }

 private:
  void value(const PickleValue& v, int depth) {
    if (depth > kMaxDepth) throw Error("pickle writer: nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    switch (v.kind) {
      case PickleKind::None:
        out_ += kNone;
        return;
      case PickleKind::Bool:
        out_ += v.boolean ? kNewTrue : kNewFalse;
        return;
      case PickleKind::Int:
        integer(v.integer);
        return;
      case PickleKind::Float:
        real(v.real);
        return;
      case PickleKind::String:
        string(v.text);
        return;
      case PickleKind::Bytes:
        if (options_.dialect != PickleDialect::Python2Numpy)
          throw Error("pickle writer: bytes are only written in the Python 2 dialect");
        eight_bit_string(v.text);
        return;
      case PickleKind::List:
        out_ += kEmptyList;
        batched(
            v.items.size(), [&](std::size_t i) { value(*v.items[i], depth + 1); }, kAppends);
        return;
      case PickleKind::Tuple:
        tuple(v.items.size(), [&](std::size_t i) { value(*v.items[i], depth + 1); });
        return;
      case PickleKind::Dict:
        out_ += kEmptyDict;
        batched(
            v.entries.size(),
            [&](std::size_t i) {
              value(*v.entries[i].first, depth + 1);
              value(*v.entries[i].second, depth + 1);
            },
            kSetItems);
        return;
      case PickleKind::Array:
        if (options_.dialect == PickleDialect::TorchSave)
          tensor(*v.array);
        else
          numpy_array(*v.array);
        return;
      case PickleKind::Sparse:
        sparse(*v.sparse);
        return;
      default:
        throw Error("pickle writer: cannot write a " + v.type_name());
    }
  }

  void integer(std::int64_t n) {
    if (n >= 0 && n < 256) {
      out_ += kBinInt1;
      put_le(static_cast<std::uint64_t>(n), 1);
    } else if (n >= 0 && n < 65536) {
      out_ += kBinInt2;
      put_le(static_cast<std::uint64_t>(n), 2);
    } else if (n >= std::numeric_limits<std::int32_t>::min() && n <= std::numeric_limits<std::int32_t>::max()) {
      out_ += kBinInt;
      put_le(static_cast<std::uint32_t>(static_cast<std::int32_t>(n)), 4);
    } else {
      // LONG1: the shortest little-endian two's complement that keeps the sign.
      std::string bytes;
      auto rest = static_cast<std::uint64_t>(n);
      for (int b = 0; b < 8; ++b, rest >>= 8) bytes += static_cast<char>(rest & 0xFF);
      while (bytes.size() > 1) {
        const auto last = static_cast<unsigned char>(bytes.back());
        const auto before = static_cast<unsigned char>(bytes[bytes.size() - 2]);
        if ((last == 0x00 && !(before & 0x80)) || (last == 0xFF && (before & 0x80)))
          bytes.pop_back();
        else
          break;
      }
      out_ += kLong1;
      out_ += static_cast<char>(bytes.size());
      out_ += bytes;
    }
  }

  void real(double x) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    out_ += kBinFloat;
    for (int b = 7; b >= 0; --b) out_ += static_cast<char>((bits >> (8 * b)) & 0xFF);
  }

  // A Python str: latin-1 bytes for Python 2 (which is how those readers decode them), UTF-8 for
  // Python 3.
  void string(const std::string& utf8) {
    if (options_.dialect == PickleDialect::TorchSave) {
      out_ += kBinUnicode;
      put_le(utf8.size(), 4);
      out_ += utf8;
      return;
    }
    eight_bit_string(latin1(utf8));
  }

  void eight_bit_string(const std::string& bytes) {
    if (bytes.size() < 256) {
      out_ += kShortBinString;
      out_ += static_cast<char>(bytes.size());
    } else {
      if (bytes.size() > std::numeric_limits<std::int32_t>::max())
        throw Error("pickle writer: a string of " + std::to_string(bytes.size()) + " bytes is too long for protocol 2");
      out_ += kBinString;
      put_le(bytes.size(), 4);
    }
    out_ += bytes;
  }

  static std::string latin1(const std::string& utf8) {
    std::string out;
    for (std::size_t i = 0; i < utf8.size(); ++i) {
      const auto c = static_cast<unsigned char>(utf8[i]);
      if (c < 0x80) {
        out += static_cast<char>(c);
      } else if ((c == 0xC2 || c == 0xC3) && i + 1 < utf8.size()) {
        out += static_cast<char>(((c & 0x03) << 6) | (static_cast<unsigned char>(utf8[++i]) & 0x3F));
      } else {
        throw Error("pickle writer: string '" + utf8 +
                    "' has characters outside latin-1, which Python 2 str cannot hold");
      }
    }
    return out;
  }

  void global(const std::string& module, const std::string& name) {
    out_ += kGlobal;
    out_ += module + "\n" + name + "\n";
  }

  template <typename Item>
  void tuple(std::size_t size, Item&& item) {
    static constexpr char kSmall[] = {kEmptyTuple, kTuple1, kTuple2, kTuple3};
    if (size > 3) out_ += kMark;
    for (std::size_t i = 0; i < size; ++i) item(i);
    out_ += size <= 3 ? kSmall[size] : kTuple;
  }

  void int_tuple(const std::vector<std::int64_t>& values) {
    tuple(values.size(), [&](std::size_t i) { integer(values[i]); });
  }

  template <typename Item>
  void batched(std::size_t size, Item&& item, char opcode) {
    for (std::size_t start = 0; start < size; start += kBatchSize) {
      out_ += kMark;
      for (std::size_t i = start; i < std::min(size, start + kBatchSize); ++i) item(i);
      out_ += opcode;
    }
  }

  // numpy.ndarray.__reduce__: _reconstruct(ndarray, (0,), 'b') then __setstate__((1, shape,
  // dtype, is_fortran, raw bytes)).
  void numpy_array(const NdArray& array) {
    const NumpyType type = numpy_type(array.dtype);
    global("numpy.core.multiarray", "_reconstruct");
    global("numpy", "ndarray");
    int_tuple({0});
    eight_bit_string("b");
    out_ += kTuple3;
    out_ += kReduce;
    out_ += kMark;
    integer(1);
    int_tuple(array.shape);
    global("numpy", "dtype");
    eight_bit_string(type.name);
    out_ += kNewFalse;
    out_ += kNewTrue;
    out_ += kTuple3;
    out_ += kReduce;
    out_ += kMark;  // dtype state: (3, order, None, None, None, -1, -1, 0)
    integer(3);
    eight_bit_string(std::string(1, type.order));
    out_ += kNone;
    out_ += kNone;
    out_ += kNone;
    integer(-1);
    integer(-1);
    integer(0);
    out_ += kTuple;
    out_ += kBuild;
    out_ += kNewFalse;
    eight_bit_string(std::string(array.data.begin(), array.data.end()));
    out_ += kTuple;
    out_ += kBuild;
  }

  // An instance of a plain Python class (protocol 2): NEWOBJ(cls, ()) then BUILD(__dict__).
  void sparse(const SparseMatrixData& matrix) {
    if (options_.dialect != PickleDialect::Python2Numpy)
      throw Error("pickle writer: scipy sparse matrices are only written in the Python 2 dialect");
    if (matrix.column_major)
      global("scipy.sparse.csc", "csc_matrix");
    else
      global("scipy.sparse.csr", "csr_matrix");
    out_ += kEmptyTuple;
    out_ += kNewObj;
    out_ += kEmptyDict;
    out_ += kMark;
    string("_shape");
    int_tuple({matrix.rows, matrix.cols});
    string("maxprint");
    integer(50);
    string("indices");
    numpy_array(matrix.indices);
    string("indptr");
    numpy_array(matrix.indptr);
    string("data");
    numpy_array(matrix.data);
    out_ += kSetItems;
    out_ += kBuild;
  }

  void tensor(const NdArray& array) {
    const NumpyType type = numpy_type(array.dtype);
    const std::string key = options_.add_storage(array);
    std::vector<std::int64_t> stride(array.shape.size(), 1);
    for (std::size_t k = array.shape.size(); k-- > 1;) stride[k - 1] = stride[k] * array.shape[k];
    global("torch._utils", "_rebuild_tensor_v2");
    out_ += kMark;
    out_ += kMark;
    string("storage");
    global("torch", type.torch_storage);
    string(key);
    string("cpu");
    integer(array.size());
    out_ += kTuple;
    out_ += kBinPersId;
    integer(0);
    int_tuple(array.shape);
    int_tuple(stride);
    out_ += kNewFalse;
    global("collections", "OrderedDict");
    out_ += kEmptyTuple;
    out_ += kReduce;
    out_ += kTuple;
    out_ += kReduce;
  }

  void put_le(std::uint64_t value, int width) {
    for (int b = 0; b < width; ++b) out_ += static_cast<char>((value >> (8 * b)) & 0xFF);
  }

  const PickleWriteOptions& options_;
  std::string out_;
};

}  // namespace

std::string serialize_pickle(const PickleValue& root, const PickleWriteOptions& options) {
  return PickleWriter(options).finish(root);
}

}  // namespace varen::model
