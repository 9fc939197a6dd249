#pragma once
// The allow-list of the restricted pickle reader: the only Python globals a model file may
// name, and how each is rebuilt as plain data instead of being called.
//
//   numpy     core.multiarray._reconstruct + ndarray.__setstate__, core.numeric._frombuffer,
//             core.multiarray.scalar, dtype (also the numpy 2 `numpy._core` paths);
//   scipy     sparse csc_matrix / csr_matrix (and *_array), old and new module paths;
//   chumpy    ch.Ch (unwrapped to its array `x`);
//   python    collections.OrderedDict, copyreg._reconstructor / __newobj__ helpers,
//             _codecs.encode (how protocol 2 stores bytes), builtins.object/set/frozenset;
//   torch     _utils._rebuild_tensor_v2, _utils._rebuild_parameter, the typed storage classes
//             (FloatStorage, DoubleStorage, LongStorage, IntStorage, ...).
//
// Every function throws varen::Error "<file>: <what>" naming the global or the bad argument.

#include <cstdint>
#include <string>

#include "varen/model/io/pickle_value.h"

namespace varen::model {

// How many bytes of array data the rebuilding of one pickle may still produce. Memo references
// let a tiny file name one large buffer many times; charging every array built keeps the
// memory a file can claim proportional to its size. The reader starts at 8 x the pickle's size
// + 64 MiB and adds 4 x the size of each torch storage a persistent id resolves to.
struct PickleBudget {
  std::int64_t remaining_bytes = 0;

  // Takes `bytes` from the budget; throws "<file>: <what> ... exceeds the memory budget" when
  // not enough remains.
  void charge(std::int64_t bytes, const std::string& what, const std::string& file);
};

// The Global value for `module`.`name` (Python 2 module names are mapped to their Python 3
// spelling first). Throws "global 'os.system' is not allowed ..." for anything else.
PickleValuePtr resolve_pickle_global(const std::string& module, const std::string& name, const std::string& file);

// REDUCE: `callable(*args)` for an allow-listed callable.
PickleValuePtr reduce_pickle_global(const PickleValue& callable, const PickleValue& args, PickleBudget& budget,
                                    const std::string& file);

// NEWOBJ: `cls.__new__(cls, *args)` for an allow-listed class.
PickleValuePtr new_pickle_object(const PickleValue& cls, const PickleValue& args, const std::string& file);

// BUILD: gives `object` its pickled `state` (ndarray.__setstate__, Ch and sparse __dict__).
// `object` is rebuilt in place, e.g. an ndarray under construction becomes an Array.
void build_pickle_object(PickleValue& object, const PickleValue& state, PickleBudget& budget, const std::string& file);

// The element type of a torch storage class Global (torch.FloatStorage -> Float32).
DType torch_storage_dtype(const PickleValue& storage_class, const std::string& file);

}  // namespace varen::model
