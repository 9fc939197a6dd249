#include "varen/model/io/pickle_globals.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "varen/model/error.h"

namespace varen::model {
namespace {

enum class Allowed : std::int64_t {
  NumpyReconstruct,
  NumpyNdarray,
  NumpyDtype,
  NumpyScalar,
  NumpyFrombuffer,
  CodecsEncode,
  OrderedDict,
  CopyregReconstructor,
  BuiltinsObject,
  BuiltinsSet,
  BuiltinsFrozenset,
  BuiltinsBytes,
  ScipyCsc,
  ScipyCsr,
  ChumpyCh,
  TorchRebuildTensorV2,
  TorchRebuildParameter,
  TorchFloatStorage,
  TorchDoubleStorage,
  TorchLongStorage,
  TorchIntStorage,
  TorchBoolStorage,
  TorchByteStorage,
};

struct AllowedGlobal {
  const char* module;
  const char* name;
  Allowed id;
};

// Module paths seen in the wild: numpy 1.x and 2.x, scipy before and after 1.8, chumpy, torch.
const AllowedGlobal kAllowList[] = {
    {"numpy.core.multiarray", "_reconstruct", Allowed::NumpyReconstruct},
    {"numpy._core.multiarray", "_reconstruct", Allowed::NumpyReconstruct},
    {"numpy", "ndarray", Allowed::NumpyNdarray},
    {"numpy", "dtype", Allowed::NumpyDtype},
    {"numpy.core.multiarray", "scalar", Allowed::NumpyScalar},
    {"numpy._core.multiarray", "scalar", Allowed::NumpyScalar},
    {"numpy.core.numeric", "_frombuffer", Allowed::NumpyFrombuffer},
    {"numpy._core.numeric", "_frombuffer", Allowed::NumpyFrombuffer},
    {"_codecs", "encode", Allowed::CodecsEncode},
    {"collections", "OrderedDict", Allowed::OrderedDict},
    {"copyreg", "_reconstructor", Allowed::CopyregReconstructor},
    {"builtins", "object", Allowed::BuiltinsObject},
    {"builtins", "set", Allowed::BuiltinsSet},
    {"builtins", "frozenset", Allowed::BuiltinsFrozenset},
    {"builtins", "bytes", Allowed::BuiltinsBytes},
    {"scipy.sparse.csc", "csc_matrix", Allowed::ScipyCsc},
    {"scipy.sparse._csc", "csc_matrix", Allowed::ScipyCsc},
    {"scipy.sparse._csc", "csc_array", Allowed::ScipyCsc},
    {"scipy.sparse.csr", "csr_matrix", Allowed::ScipyCsr},
    {"scipy.sparse._csr", "csr_matrix", Allowed::ScipyCsr},
    {"scipy.sparse._csr", "csr_array", Allowed::ScipyCsr},
    {"chumpy.ch", "Ch", Allowed::ChumpyCh},
    {"torch._utils", "_rebuild_tensor_v2", Allowed::TorchRebuildTensorV2},
    {"torch._utils", "_rebuild_parameter", Allowed::TorchRebuildParameter},
    {"torch", "FloatStorage", Allowed::TorchFloatStorage},
    {"torch", "DoubleStorage", Allowed::TorchDoubleStorage},
    {"torch", "LongStorage", Allowed::TorchLongStorage},
    {"torch", "IntStorage", Allowed::TorchIntStorage},
    {"torch", "BoolStorage", Allowed::TorchBoolStorage},
    {"torch", "ByteStorage", Allowed::TorchByteStorage},
};

Allowed id_of(const PickleValue& value) { return static_cast<Allowed>(value.integer); }

bool is_global(const PickleValue& value, Allowed id) { return value.kind == PickleKind::Global && id_of(value) == id; }

bool is_object(const PickleValue& value, Allowed id) { return value.kind == PickleKind::Object && id_of(value) == id; }

std::string argument_name(const PickleValue& callable, std::size_t index) {
  return callable.text + " argument " + std::to_string(index + 1);
}

const PickleValue& argument(const PickleValue& callable, const PickleValue& args, std::size_t index,
                            const std::string& file) {
  if (index >= args.items.size())
    throw file_error(file, callable.text + " needs at least " + std::to_string(index + 1) + " arguments, got " +
                               std::to_string(args.items.size()));
  return *args.items[index];
}

std::int64_t int_argument(const PickleValue& value, const std::string& what, const std::string& file) {
  try {
    return value.as_int(what);
  } catch (const Error& error) {
    throw file_error(file, error.what());
  }
}

std::vector<std::int64_t> int_tuple(const PickleValue& value, const std::string& what, const std::string& file) {
  if (value.kind != PickleKind::Tuple && value.kind != PickleKind::List)
    throw file_error(file, what + ": expected a tuple of integers, got " + value.type_name());
  std::vector<std::int64_t> result;
  for (const auto& item : value.items) result.push_back(int_argument(*item, what, file));
  return result;
}

// The bytes of a buffer argument: bytes, or a latin-1 decoded Python 2 string (as numpy does).
std::string raw_bytes(const PickleValue& value, const std::string& what, PickleBudget& budget,
                      const std::string& file) {
  budget.charge(static_cast<std::int64_t>(value.text.size()), what, file);
  if (value.kind == PickleKind::Bytes) return value.text;
  if (value.kind != PickleKind::String) throw file_error(file, what + ": expected bytes, got " + value.type_name());
  std::string out;
  out.reserve(value.text.size());
  const auto& text = value.text;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if ((c == 0xC2 || c == 0xC3) && i + 1 < text.size()) {
      out.push_back(static_cast<char>(((c & 0x03) << 6) | (static_cast<unsigned char>(text[++i]) & 0x3F)));
    } else {
      throw file_error(file, what + ": string has characters outside latin-1");
    }
  }
  return out;
}

// A numpy element type as pickled: byte order, kind letter and item size.
struct NumpyType {
  char order = '=';
  char kind = 'f';
  int item_size = 8;
  int unicode_length = 0;
  std::string descr;
};

NumpyType parse_descr(const std::string& descr, const std::string& file) {
  NumpyType type;
  type.descr = descr;
  std::size_t i = 0;
  if (i < descr.size() && std::strchr("<>|=", descr[i])) type.order = descr[i++];
  if (i >= descr.size()) throw file_error(file, "numpy dtype '" + descr + "' has no type letter");
  type.kind = descr[i++];
  if (type.kind == '?') {
    type.kind = 'b';
    type.item_size = 1;
    return type;
  }
  const std::string digits = descr.substr(i);
  if (digits.empty() || digits.size() > 6 || !std::all_of(digits.begin(), digits.end(), ::isdigit))
    throw file_error(file, "numpy dtype '" + descr + "' is not supported");
  const int count = std::stoi(digits);
  if (type.kind == 'U') {
    type.unicode_length = count;
    type.item_size = 4 * count;
  } else {
    type.item_size = count;
  }
  return type;
}

// Where a numpy type lands in NdArray, or a refusal naming it.
DType target_dtype(const NumpyType& type, const std::string& file) {
  const int size = type.item_size;
  switch (type.kind) {
    case 'b':
      if (size == 1) return DType::Bool;
      break;
    case 'u':
      if (size == 1) return DType::UInt8;
      if (size == 2) return DType::Int32;
      if (size == 4 || size == 8) return DType::Int64;
      break;
    case 'i':
      if (size == 1 || size == 2 || size == 4) return DType::Int32;
      if (size == 8) return DType::Int64;
      break;
    case 'f':
      if (size == 4) return DType::Float32;
      if (size == 8) return DType::Float64;
      break;
    case 'U':
      return DType::Unicode;
    default:
      break;
  }
  throw file_error(file,
                   "numpy dtype '" + type.descr + "' is not supported (expected bool, integer, float32/64 or unicode)");
}

std::int64_t element_count(const std::vector<std::int64_t>& shape, const std::string& what, const std::string& file) {
  std::int64_t count = 1;
  for (const std::int64_t extent : shape) {
    if (extent < 0) throw file_error(file, what + ": negative extent in its shape");
    if (extent != 0 && count > std::numeric_limits<std::int64_t>::max() / extent)
      throw file_error(file, what + ": shape has too many elements");
    count *= extent;
  }
  return count;
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

// Converts one element of a numpy type to its NdArray type (little-endian).
void convert_element(const unsigned char* in, const NumpyType& type, DType target, unsigned char* out,
                     const std::string& file) {
  unsigned char swapped[8];
  if (type.order == '>' && type.item_size > 1 && type.kind != 'U') {
    for (int i = 0; i < type.item_size; ++i) swapped[i] = in[type.item_size - 1 - i];
    in = swapped;
  }
  const int target_size = dtype_item_size(target, type.unicode_length);
  if (type.kind == 'f' || type.kind == 'b' || target_size == type.item_size) {
    if (type.kind == 'U' && type.order == '>') {
      for (int i = 0; i < type.item_size; i += 4)
        for (int b = 0; b < 4; ++b) out[i + b] = in[i + 3 - b];
    } else {
      std::memcpy(out, in, static_cast<std::size_t>(target_size));
    }
    return;
  }
  std::uint64_t bits = 0;
  for (int i = type.item_size - 1; i >= 0; --i) bits = (bits << 8) | in[i];
  std::int64_t value = 0;
  if (type.kind == 'i') {
    const int shift = 64 - 8 * type.item_size;
    value = static_cast<std::int64_t>(bits << shift) >> shift;
  } else {
    if (bits > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      throw file_error(file, "uint64 value " + std::to_string(bits) + " does not fit in int64");
    value = static_cast<std::int64_t>(bits);
  }
  if (target == DType::Int32) {
    const auto narrow = static_cast<std::int32_t>(value);
    std::memcpy(out, &narrow, 4);
  } else {
    std::memcpy(out, &value, 8);
  }
}

// Column-major (Fortran) element order to row-major, for elements of `item_size` bytes.
std::vector<unsigned char> fortran_to_c(const std::vector<unsigned char>& data, const std::vector<std::int64_t>& shape,
                                        int item_size) {
  std::vector<unsigned char> out(data.size());
  const std::size_t rank = shape.size();
  std::vector<std::int64_t> c_strides(rank, 1);
  for (std::size_t k = rank; k-- > 1;) c_strides[k - 1] = c_strides[k] * shape[k];
  std::vector<std::int64_t> index(rank, 0);
  const std::size_t count = data.size() / static_cast<std::size_t>(item_size);
  for (std::size_t f = 0; f < count; ++f) {
    std::int64_t c = 0;
    for (std::size_t k = 0; k < rank; ++k) c += index[k] * c_strides[k];
    std::memcpy(&out[static_cast<std::size_t>(c) * item_size], &data[f * item_size],
                static_cast<std::size_t>(item_size));
    for (std::size_t k = 0; k < rank; ++k) {  // Fortran order: the first axis varies fastest.
      if (++index[k] < shape[k]) break;
      index[k] = 0;
    }
  }
  return out;
}

NdArray make_numpy_array(const NumpyType& type, const std::vector<std::int64_t>& shape, bool fortran,
                         const std::string& raw, PickleBudget& budget, const std::string& file) {
  const DType target = target_dtype(type, file);
  const std::int64_t count = element_count(shape, "numpy array " + shape_text(shape), file);
  if (type.item_size <= 0 || count > static_cast<std::int64_t>(raw.size()) / type.item_size ||
      count * type.item_size != static_cast<std::int64_t>(raw.size()))
    throw file_error(file,
                     "numpy array " + shape_text(shape) + " of dtype '" + type.descr + "' needs " +
                         (count > static_cast<std::int64_t>(raw.size()) ? std::string("more than ") : std::string()) +
                         std::to_string(std::min<std::int64_t>(count, static_cast<std::int64_t>(raw.size())) *
                                        std::max(type.item_size, 1)) +
                         " bytes of data, the pickle holds " + std::to_string(raw.size()));
  NdArray array;
  array.dtype = target;
  array.unicode_length = type.unicode_length;
  array.shape = shape;
  const int target_size = dtype_item_size(target, type.unicode_length);
  budget.charge(count * target_size * (fortran ? 2 : 1), "numpy array " + shape_text(shape), file);
  array.data.resize(static_cast<std::size_t>(count) * static_cast<std::size_t>(target_size));
  const auto* in = reinterpret_cast<const unsigned char*>(raw.data());
  for (std::int64_t i = 0; i < count; ++i)
    convert_element(in + i * type.item_size, type, target, &array.data[static_cast<std::size_t>(i * target_size)],
                    file);
  if (fortran && shape.size() > 1 && count > 0) array.data = fortran_to_c(array.data, shape, target_size);
  return array;
}

// The descr of a numpy.dtype object ("<f8"), including the byte order its BUILD state gave.
NumpyType dtype_of(const PickleValue& value, const std::string& what, const std::string& file) {
  if (!is_object(value, Allowed::NumpyDtype))
    throw file_error(file, what + ": expected a numpy.dtype, got " + value.type_name());
  return parse_descr(value.pending->text, file);
}

PickleValuePtr array_value(NdArray array) {
  auto value = make_pickle_value(PickleKind::Array);
  value->array = std::make_shared<NdArray>(std::move(array));
  return value;
}

PickleValuePtr make_object(const PickleValue& cls) {
  auto object = make_pickle_value(PickleKind::Object);
  object->integer = cls.integer;
  object->text = cls.text;
  return object;
}

// ndarray.__setstate__((version, shape, dtype, is_fortran, rawdata)); the version is optional.
void build_ndarray(PickleValue& object, const PickleValue& state, PickleBudget& budget, const std::string& file) {
  if (state.kind != PickleKind::Tuple || (state.items.size() != 4 && state.items.size() != 5))
    throw file_error(file, "numpy array state must be a 4- or 5-tuple, got " + state.type_name());
  const std::size_t first = state.items.size() - 4;
  const auto shape = int_tuple(*state.items[first], "numpy array shape", file);
  const NumpyType type = dtype_of(*state.items[first + 1], "numpy array dtype", file);
  const bool fortran = int_argument(*state.items[first + 2], "numpy array is_fortran", file) != 0;
  const PickleValue& data = *state.items[first + 3];
  if (data.kind == PickleKind::List)
    throw file_error(file, "numpy arrays of Python objects (dtype 'O') are not supported");
  const std::string raw = raw_bytes(data, "numpy array data", budget, file);
  object.array = std::make_shared<NdArray>(make_numpy_array(type, shape, fortran, raw, budget, file));
  object.kind = PickleKind::Array;
}

std::shared_ptr<NdArray> required_array(const PickleValue& state, const std::string& key, const std::string& owner,
                                        const std::string& file) {
  const PickleValue* value = state.find(key);
  if (value == nullptr) throw key_error(file, key, owner + " state has no '" + key + "'");
  if (value->kind != PickleKind::Array)
    throw key_error(file, key, owner + " state: expected a numpy array, got " + value->type_name());
  return value->array;
}

void build_sparse(PickleValue& object, const PickleValue& state, const std::string& file) {
  const std::string owner = object.text;
  if (state.kind != PickleKind::Dict) throw file_error(file, owner + " state must be a dict, got " + state.type_name());
  auto sparse = std::make_shared<SparseMatrixData>();
  sparse->column_major = id_of(object) == Allowed::ScipyCsc;
  sparse->data = *required_array(state, "data", owner, file);
  sparse->indices = *required_array(state, "indices", owner, file);
  sparse->indptr = *required_array(state, "indptr", owner, file);
  const PickleValue* shape = state.find("_shape");
  if (shape == nullptr) shape = state.find("shape");
  if (shape == nullptr) throw key_error(file, "_shape", owner + " state has no shape");
  const auto extents = int_tuple(*shape, owner + " shape", file);
  if (extents.size() != 2 || extents[0] < 0 || extents[1] < 0)
    throw key_error(file, "_shape", owner + " shape must be two non-negative integers");
  sparse->rows = extents[0];
  sparse->cols = extents[1];
  object.sparse = sparse;
  object.kind = PickleKind::Sparse;
}

// A chumpy Ch pickles its __dict__; the value lives under `x`.
void build_chumpy(PickleValue& object, const PickleValue& state, const std::string& file) {
  if (state.kind != PickleKind::Dict)
    throw file_error(file, "chumpy.ch.Ch state must be a dict, got " + state.type_name());
  const PickleValue* x = state.find("x");
  if (x == nullptr) throw key_error(file, "x", "chumpy.ch.Ch state has no array 'x'");
  if (x->kind == PickleKind::Array) {
    object.array = x->array;
  } else if (x->kind == PickleKind::Int || x->kind == PickleKind::Float) {
    object.array = std::make_shared<NdArray>(NdArray::from_matrix(Eigen::MatrixXd::Constant(1, 1, x->as_double("x"))));
    object.array->shape.clear();
  } else {
    throw key_error(file, "x", "chumpy.ch.Ch: expected a numpy array, got " + x->type_name());
  }
  object.kind = PickleKind::Array;
}

DType storage_dtype(Allowed id) {
  switch (id) {
    case Allowed::TorchFloatStorage:
      return DType::Float32;
    case Allowed::TorchDoubleStorage:
      return DType::Float64;
    case Allowed::TorchLongStorage:
      return DType::Int64;
    case Allowed::TorchIntStorage:
      return DType::Int32;
    case Allowed::TorchBoolStorage:
      return DType::Bool;
    default:
      return DType::UInt8;
  }
}

// torch._utils._rebuild_tensor_v2(storage, offset, size, stride, requires_grad, hooks[, metadata]).
PickleValuePtr rebuild_tensor(const PickleValue& callable, const PickleValue& args, PickleBudget& budget,
                              const std::string& file) {
  const PickleValue& storage_value = argument(callable, args, 0, file);
  if (storage_value.kind != PickleKind::Storage)
    throw file_error(file, argument_name(callable, 0) + ": expected a torch storage, got " + storage_value.type_name());
  const TorchStorage& storage = *storage_value.storage;
  const std::int64_t offset = int_argument(argument(callable, args, 1, file), argument_name(callable, 1), file);
  const auto size = int_tuple(argument(callable, args, 2, file), argument_name(callable, 2), file);
  const auto stride = int_tuple(argument(callable, args, 3, file), argument_name(callable, 3), file);
  const std::string what = "tensor " + shape_text(size) + " in storage '" + storage.key + "'";
  if (size.size() != stride.size()) throw file_error(file, what + ": size and stride differ in length");
  const std::int64_t count = element_count(size, what, file);
  if (offset < 0) throw file_error(file, what + ": negative storage offset");
  std::int64_t last = offset;
  for (std::size_t k = 0; k < size.size(); ++k) {
    if (stride[k] < 0) throw file_error(file, what + ": negative stride");
    if (size[k] > 0 && stride[k] > (std::numeric_limits<std::int64_t>::max() - last) / size[k])
      throw file_error(file, what + ": strides overflow");
    if (size[k] > 0) last += (size[k] - 1) * stride[k];
  }
  if (count > 0 && last >= storage.numel)
    throw file_error(
        file, what + ": reaches element " + std::to_string(last) + " of a storage of " + std::to_string(storage.numel));
  if (count > storage.numel)
    throw file_error(file, what + ": has more elements than its storage (expanded views are not supported)");
  NdArray array;
  array.dtype = storage.dtype;
  array.shape = size;
  const int item = dtype_item_size(storage.dtype, 0);
  budget.charge(count * item, what, file);
  array.data.resize(static_cast<std::size_t>(count) * item);
  std::vector<std::int64_t> index(size.size(), 0);
  const auto* in = reinterpret_cast<const unsigned char*>(storage.bytes->data());
  for (std::int64_t i = 0; i < count; ++i) {
    std::int64_t source = offset;
    for (std::size_t k = 0; k < size.size(); ++k) source += index[k] * stride[k];
    std::memcpy(&array.data[static_cast<std::size_t>(i) * item], in + source * item, static_cast<std::size_t>(item));
    for (std::size_t k = size.size(); k-- > 0;) {
      if (++index[k] < size[k]) break;
      index[k] = 0;
    }
  }
  return array_value(std::move(array));
}

}  // namespace

PickleValuePtr resolve_pickle_global(const std::string& module, const std::string& name, const std::string& file) {
  std::string python3_module = module;
  if (module == "copy_reg") python3_module = "copyreg";
  if (module == "__builtin__") python3_module = "builtins";
  for (const auto& entry : kAllowList) {
    if (python3_module == entry.module && name == entry.name) {
      auto value = make_pickle_value(PickleKind::Global);
      value->integer = static_cast<std::int64_t>(entry.id);
      value->text = python3_module + "." + name;
      return value;
    }
  }
  throw file_error(file, "global '" + module + "." + name +
                             "' is not allowed: model files may only contain numpy, scipy.sparse, chumpy and torch "
                             "data (a pickle naming other globals can run code, so it is refused)");
}

void PickleBudget::charge(std::int64_t bytes, const std::string& what, const std::string& file) {
  if (bytes > remaining_bytes)
    throw file_error(file, what + ": " + std::to_string(bytes) +
                               " more bytes of array data exceed the memory budget of this file (" +
                               std::to_string(remaining_bytes) +
                               " bytes remain); the pickle reuses its buffers implausibly often");
  remaining_bytes -= bytes;
}

PickleValuePtr reduce_pickle_global(const PickleValue& callable, const PickleValue& args, PickleBudget& budget,
                                    const std::string& file) {
  if (callable.kind != PickleKind::Global)
    throw file_error(file, "REDUCE on a " + callable.type_name() + ", which is not callable");
  switch (id_of(callable)) {
    case Allowed::NumpyReconstruct: {
      const PickleValue& cls = argument(callable, args, 0, file);
      if (!is_global(cls, Allowed::NumpyNdarray))
        throw file_error(file, "numpy _reconstruct of " + cls.type_name() + " (only numpy.ndarray is supported)");
      return make_object(cls);
    }
    case Allowed::NumpyDtype: {
      const PickleValue& descr = argument(callable, args, 0, file);
      if (descr.kind != PickleKind::String)
        throw file_error(file, "numpy.dtype: expected a type string, got " + descr.type_name());
      auto dtype = make_object(callable);
      dtype->pending = make_pickle_value(PickleKind::String);
      dtype->pending->text = descr.text;
      parse_descr(descr.text, file);
      return dtype;
    }
    case Allowed::NumpyScalar: {
      const NumpyType type = dtype_of(argument(callable, args, 0, file), "numpy scalar dtype", file);
      const std::string raw = raw_bytes(argument(callable, args, 1, file), "numpy scalar data", budget, file);
      return array_value(make_numpy_array(type, {}, false, raw, budget, file));
    }
    case Allowed::NumpyFrombuffer: {
      const std::string raw = raw_bytes(argument(callable, args, 0, file), "numpy _frombuffer data", budget, file);
      const NumpyType type = dtype_of(argument(callable, args, 1, file), "numpy _frombuffer dtype", file);
      const auto shape = int_tuple(argument(callable, args, 2, file), "numpy _frombuffer shape", file);
      const PickleValue& order = argument(callable, args, 3, file);
      if (!order.is_string() || (order.text != "C" && order.text != "F"))
        throw file_error(file, "numpy _frombuffer order must be 'C' or 'F'");
      return array_value(make_numpy_array(type, shape, order.text == "F", raw, budget, file));
    }
    case Allowed::CodecsEncode: {
      const PickleValue& encoding = argument(callable, args, 1, file);
      if (!encoding.is_string() || (encoding.text != "latin1" && encoding.text != "latin-1"))
        throw file_error(file, "_codecs.encode is only allowed with the latin1 encoding");
      auto bytes = make_pickle_value(PickleKind::Bytes);
      bytes->text = raw_bytes(argument(callable, args, 0, file), "_codecs.encode", budget, file);
      return bytes;
    }
    case Allowed::OrderedDict: {
      auto dict = make_pickle_value(PickleKind::Dict);
      if (!args.items.empty()) {
        const PickleValue& pairs = *args.items[0];
        if (pairs.kind != PickleKind::List && pairs.kind != PickleKind::Tuple)
          throw file_error(file, "collections.OrderedDict: expected a list of pairs, got " + pairs.type_name());
        for (const auto& pair : pairs.items) {
          if (pair->kind != PickleKind::Tuple || pair->items.size() != 2)
            throw file_error(file, "collections.OrderedDict: expected (key, value) pairs");
          dict->entries.emplace_back(pair->items[0], pair->items[1]);
          dict->depth = std::max(dict->depth, std::max(pair->items[0]->depth, pair->items[1]->depth) + 1);
        }
      }
      return dict;
    }
    case Allowed::CopyregReconstructor: {
      const PickleValue& base = argument(callable, args, 1, file);
      if (!is_global(base, Allowed::BuiltinsObject))
        throw file_error(file, "copyreg._reconstructor with base " + base.type_name() + " (only object is supported)");
      return new_pickle_object(argument(callable, args, 0, file), *make_pickle_value(PickleKind::Tuple), file);
    }
    case Allowed::BuiltinsSet:
    case Allowed::BuiltinsFrozenset: {
      auto set = make_pickle_value(PickleKind::Set);
      if (!args.items.empty()) {
        const PickleValue& items = *args.items[0];
        if (items.kind != PickleKind::List && items.kind != PickleKind::Tuple && items.kind != PickleKind::Set)
          throw file_error(file, callable.text + ": expected a list, got " + items.type_name());
        set->items = items.items;
        set->depth = items.depth;
      }
      return set;
    }
    case Allowed::BuiltinsBytes: {  // Protocol 2 writes b'' as bytes().
      if (!args.items.empty()) throw file_error(file, "builtins.bytes is only allowed without arguments");
      return make_pickle_value(PickleKind::Bytes);
    }
    case Allowed::TorchRebuildTensorV2:
      return rebuild_tensor(callable, args, budget, file);
    case Allowed::TorchRebuildParameter: {
      const PickleValue& tensor = argument(callable, args, 0, file);
      if (tensor.kind != PickleKind::Array)
        throw file_error(file, "torch._utils._rebuild_parameter: expected a tensor, got " + tensor.type_name());
      auto parameter = make_pickle_value(PickleKind::Array);
      parameter->array = tensor.array;  // Shared, not copied: a memoized tensor may be wrapped many times.
      return parameter;
    }
    default:
      throw file_error(file, "global '" + callable.text + "' cannot be called");
  }
}

PickleValuePtr new_pickle_object(const PickleValue& cls, const PickleValue& args, const std::string& file) {
  if (cls.kind != PickleKind::Global)
    throw file_error(file, "NEWOBJ on a " + cls.type_name() + ", which is not a class");
  switch (id_of(cls)) {
    case Allowed::ChumpyCh:
    case Allowed::ScipyCsc:
    case Allowed::ScipyCsr:
      return make_object(cls);
    case Allowed::OrderedDict:
      return make_pickle_value(PickleKind::Dict);
    case Allowed::BuiltinsSet:
      return make_pickle_value(PickleKind::Set);
    default:
      (void)args;
      throw file_error(file, "global '" + cls.text + "' cannot be instantiated");
  }
}

void build_pickle_object(PickleValue& object, const PickleValue& state, PickleBudget& budget, const std::string& file) {
  if (object.kind == PickleKind::Dict && (state.kind == PickleKind::Dict || state.kind == PickleKind::None))
    return;  // Attributes of an OrderedDict (torch's `_metadata`): not model data.
  if (object.kind != PickleKind::Object)
    throw file_error(file, "BUILD on a " + object.type_name() + ", which takes no state");
  switch (id_of(object)) {
    case Allowed::NumpyNdarray:
      build_ndarray(object, state, budget, file);
      break;
    case Allowed::NumpyDtype: {
      if (state.kind != PickleKind::Tuple || state.items.size() < 4)
        throw file_error(file, "numpy.dtype state must be a tuple, got " + state.type_name());
      if (state.items[2]->kind != PickleKind::None || state.items[3]->kind != PickleKind::None)
        throw file_error(file, "numpy structured or sub-array dtypes are not supported");
      const PickleValue& order = *state.items[1];
      if (order.kind != PickleKind::String || order.text.size() != 1 || !std::strchr("<>|=", order.text[0]))
        throw file_error(file, "numpy.dtype state: bad byte order");
      const std::string descr = object.pending->text;
      const std::size_t letter = (!descr.empty() && std::strchr("<>|=", descr[0])) ? 1 : 0;
      object.pending->text = order.text + descr.substr(letter);
      break;
    }
    case Allowed::ChumpyCh:
      build_chumpy(object, state, file);
      break;
    case Allowed::ScipyCsc:
    case Allowed::ScipyCsr:
      build_sparse(object, state, file);
      break;
    default:
      throw file_error(file, "BUILD on a " + object.type_name() + ", which takes no state");
  }
  object.depth = std::max(object.depth, 1);
}

DType torch_storage_dtype(const PickleValue& storage_class, const std::string& file) {
  if (storage_class.kind == PickleKind::Global) {
    const Allowed id = id_of(storage_class);
    if (id >= Allowed::TorchFloatStorage && id <= Allowed::TorchByteStorage) return storage_dtype(id);
  }
  throw file_error(file, "expected a torch storage class, got " + storage_class.type_name());
}

}  // namespace varen::model
