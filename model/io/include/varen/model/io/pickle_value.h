#pragma once
// The value tree a restricted pickle read produces (pickle_reader.h). It holds only plain data:
// Python scalars, strings, containers, and the few library objects the model files contain,
// already reconstructed as data (numpy arrays, scipy sparse matrices, torch storages).
// Nothing in it can run code.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "varen/model/io/ndarray.h"

namespace varen::model {

struct PickleValue;
using PickleValuePtr = std::shared_ptr<PickleValue>;

enum class PickleKind {
  None,
  Bool,
  Int,  // Python int that fits in 64 bits (larger ones are refused by the reader).
  Float,
  String,  // Python str, as UTF-8 (Python 2 8-bit strings are decoded as latin-1, like
           // pickle.load(..., encoding="latin1")).
  Bytes,
  List,
  Tuple,
  Set,      // set or frozenset; items in pickle order.
  Dict,     // dict or OrderedDict; entries in insertion order.
  Array,    // numpy ndarray, numpy scalar (rank 0), chumpy Ch, torch tensor.
  Sparse,   // scipy.sparse csc/csr matrix.
  Global,   // An allow-listed class or function, only usable by REDUCE/NEWOBJ/BUILD.
  Object,   // An allow-listed class instance still waiting for its state (BUILD).
  Storage,  // A torch storage from a persistent reference (torch_checkpoint.h).
};

// A compressed sparse matrix as scipy stores it: `indptr` has (major dimension + 1) entries
// (columns for csc, rows for csr), `indices` and `data` have one entry per stored element.
struct SparseMatrixData {
  bool column_major = true;  // csc when true, csr when false.
  std::int64_t rows = 0;
  std::int64_t cols = 0;
  NdArray data;
  NdArray indices;
  NdArray indptr;
};

// Raw little-endian elements of one torch storage (the archive member data/<key>).
struct TorchStorage {
  DType dtype = DType::Float32;
  std::string key;
  std::int64_t numel = 0;
  std::shared_ptr<const std::string> bytes;  // numel * item size bytes.
};

struct PickleValue {
  PickleKind kind = PickleKind::None;
  bool boolean = false;
  std::int64_t integer = 0;  // Int; for Global and Object the allow-list entry (pickle_globals.h).
  double real = 0.0;
  std::string text;                   // String (UTF-8), Bytes, or the qualified name of a Global/Object.
  std::vector<PickleValuePtr> items;  // List, Tuple, Set.
  std::vector<std::pair<PickleValuePtr, PickleValuePtr>> entries;  // Dict.
  std::shared_ptr<NdArray> array;                                  // Array.
  std::shared_ptr<SparseMatrixData> sparse;                        // Sparse.
  std::shared_ptr<TorchStorage> storage;                           // Storage.
  PickleValuePtr pending;  // Object: what its constructor was given (e.g. a numpy dtype's descr).

  // Nesting depth of the value (1 for a leaf). The reader bounds it, so walking a tree
  // recursively is safe.
  int depth = 1;
  // Set once the value is stored inside another container: the reader refuses to change it
  // afterwards, which rules out reference cycles.
  bool nested = false;

  // "dict", "list", "numpy array (13873, 3) float64", ... for error messages.
  std::string type_name() const;
  bool is_string() const { return kind == PickleKind::String || kind == PickleKind::Bytes; }
  bool is_number() const;
  // The value of a Bool, Int, integral Float or a one-element integer array; throws varen::Error
  // mentioning `what` otherwise.
  std::int64_t as_int(const std::string& what) const;
  // The value of a Bool, Int, Float or one-element array.
  double as_double(const std::string& what) const;

  // Dict entry whose key is the string `key`, or nullptr.
  const PickleValue* find(const std::string& key) const;
  // String keys of a Dict, in order (other keys are skipped).
  std::vector<std::string> string_keys() const;
};

PickleValuePtr make_pickle_value(PickleKind kind);

// Builders of the values the model writers hand to serialize_pickle (pickle_writer.h).
PickleValuePtr make_pickle_int(std::int64_t value);
PickleValuePtr make_pickle_string(const std::string& utf8);
PickleValuePtr make_pickle_array(NdArray array);
PickleValuePtr make_pickle_sparse(SparseMatrixData sparse);
// A dict with string keys, in the given order.
PickleValuePtr make_pickle_dict(const std::vector<std::pair<std::string, PickleValuePtr>>& entries);

}  // namespace varen::model
