#pragma once
// Writing Python pickles (protocol 2) of plain data, in the two dialects the official model files
// use, so that the restricted reader (pickle_reader.h) and real Python (pickle, numpy, scipy,
// torch) both load them:
//
//   Python2Numpy  what Python 2 with numpy and scipy wrote for VAREN.pkl, HSMAL.pkl and SMAL.pkl:
//                 str as 8-bit strings (SHORT_BINSTRING / BINSTRING, so Python 3 reads them with
//                 pickle.load(f, encoding="latin1"), as the public loaders do); arrays through
//                 numpy.core.multiarray._reconstruct + ndarray.__setstate__ with the raw C-order
//                 little-endian bytes; sparse matrices as scipy.sparse.csc.csc_matrix (csr_matrix)
//                 rebuilt by NEWOBJ + BUILD of their __dict__.
//   TorchSave     what torch.save writes into a checkpoint's data.pkl: str as BINUNICODE; arrays as
//                 torch._utils._rebuild_tensor_v2 over a persistent storage reference
//                 ('storage', torch.<Type>Storage, key, 'cpu', numel), contiguous, offset 0,
//                 requires_grad False, no backward hooks. The storages themselves are the caller's
//                 (torch_checkpoint_writer.h).
//
// The writer emits no memo entries (every value is written where it occurs), which every
// unpickler accepts. Values: None, Bool, Int (64-bit), Float, String, Bytes (Python2Numpy only),
// List, Tuple, Dict (written as a plain dict), Array (bool, uint8, int32, int64, float32, float64),
// Sparse. Anything else (sets, globals, objects, storages, unicode arrays, nesting deeper than
// 64 levels) throws varen::Error naming the value's type.

#include <functional>
#include <string>

#include "varen/model/io/pickle_value.h"

namespace varen::model {

enum class PickleDialect { Python2Numpy, TorchSave };

struct PickleWriteOptions {
  PickleDialect dialect = PickleDialect::Python2Numpy;
  // TorchSave only, required there: stores one array's elements as a storage of the checkpoint and
  // returns its key (the `data/<key>` member). Called once per Array value, in writing order.
  std::function<std::string(const NdArray& array)> add_storage;
};

// The pickle bytes of `root` (PROTO 2 ... STOP).
std::string serialize_pickle(const PickleValue& root, const PickleWriteOptions& options = {});

}  // namespace varen::model
