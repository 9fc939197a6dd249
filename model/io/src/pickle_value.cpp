#include "varen/model/io/pickle_value.h"

#include <algorithm>
#include <cmath>

#include "varen/model/error.h"

namespace varen::model {
namespace {

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::Bool:
      return "bool";
    case DType::UInt8:
      return "uint8";
    case DType::Int32:
      return "int32";
    case DType::Int64:
      return "int64";
    case DType::Float32:
      return "float32";
    case DType::Float64:
      return "float64";
    case DType::Unicode:
      return "unicode";
  }
  return "?";
}

}  // namespace

PickleValuePtr make_pickle_value(PickleKind kind) {
  auto value = std::make_shared<PickleValue>();
  value->kind = kind;
  return value;
}

PickleValuePtr make_pickle_int(std::int64_t value) {
  auto result = make_pickle_value(PickleKind::Int);
  result->integer = value;
  return result;
}

PickleValuePtr make_pickle_string(const std::string& utf8) {
  auto result = make_pickle_value(PickleKind::String);
  result->text = utf8;
  return result;
}

PickleValuePtr make_pickle_array(NdArray array) {
  auto result = make_pickle_value(PickleKind::Array);
  result->array = std::make_shared<NdArray>(std::move(array));
  return result;
}

PickleValuePtr make_pickle_sparse(SparseMatrixData sparse) {
  auto result = make_pickle_value(PickleKind::Sparse);
  result->sparse = std::make_shared<SparseMatrixData>(std::move(sparse));
  return result;
}

PickleValuePtr make_pickle_dict(const std::vector<std::pair<std::string, PickleValuePtr>>& entries) {
  auto result = make_pickle_value(PickleKind::Dict);
  for (const auto& [key, value] : entries) {
    result->entries.emplace_back(make_pickle_string(key), value);
    result->depth = std::max(result->depth, value->depth + 1);
  }
  return result;
}

std::string PickleValue::type_name() const {
  switch (kind) {
    case PickleKind::None:
      return "None";
    case PickleKind::Bool:
      return "bool";
    case PickleKind::Int:
      return "int";
    case PickleKind::Float:
      return "float";
    case PickleKind::String:
      return "str";
    case PickleKind::Bytes:
      return "bytes";
    case PickleKind::List:
      return "list";
    case PickleKind::Tuple:
      return "tuple";
    case PickleKind::Set:
      return "set";
    case PickleKind::Dict:
      return "dict";
    case PickleKind::Array:
      return "array " + array->shape_text() + " " + dtype_name(array->dtype);
    case PickleKind::Sparse:
      return std::string(sparse->column_major ? "csc" : "csr") + " sparse matrix (" + std::to_string(sparse->rows) +
             ", " + std::to_string(sparse->cols) + ")";
    case PickleKind::Global:
      return "global " + text;
    case PickleKind::Object:
      return "unfinished " + text + " object";
    case PickleKind::Storage:
      return "torch storage";
  }
  return "?";
}

bool PickleValue::is_number() const {
  return kind == PickleKind::Bool || kind == PickleKind::Int || kind == PickleKind::Float ||
         (kind == PickleKind::Array && array->size() == 1 && array->dtype != DType::Unicode);
}

double PickleValue::as_double(const std::string& what) const {
  switch (kind) {
    case PickleKind::Bool:
      return boolean ? 1.0 : 0.0;
    case PickleKind::Int:
      return static_cast<double>(integer);
    case PickleKind::Float:
      return real;
    default:
      if (is_number()) return array->value(0);
      throw Error(what + ": expected a number, got " + type_name());
  }
}

std::int64_t PickleValue::as_int(const std::string& what) const {
  if (kind == PickleKind::Int) return integer;
  if (kind == PickleKind::Bool) return boolean ? 1 : 0;
  if (!is_number()) throw Error(what + ": expected an integer, got " + type_name());
  const double value = as_double(what);
  if (!(std::abs(value) < 9.0e15) || std::floor(value) != value)
    throw Error(what + ": expected an integer, got " + std::to_string(value));
  return static_cast<std::int64_t>(value);
}

const PickleValue* PickleValue::find(const std::string& key) const {
  if (kind != PickleKind::Dict) return nullptr;
  for (const auto& [k, v] : entries)
    if (k->is_string() && k->text == key) return v.get();
  return nullptr;
}

std::vector<std::string> PickleValue::string_keys() const {
  std::vector<std::string> keys;
  for (const auto& entry : entries)
    if (entry.first->is_string()) keys.push_back(entry.first->text);
  return keys;
}

}  // namespace varen::model
