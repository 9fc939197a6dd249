#pragma once
// Reading PyTorch checkpoints (the zip format of torch.save since PyTorch 1.6) without Python.
//
// The archive holds one top folder (named after the saved file, often `archive/`) with
// `data.pkl` and one member `data/<key>` of raw little-endian elements per storage. Tensors in
// data.pkl are `torch._utils._rebuild_tensor_v2` calls on persistent storage references
// `('storage', torch.FloatStorage, key, location, numel)`; they come back as Array values
// (NdArray in C order, the storage's dtype) with offsets and strides applied. Everything else
// goes through the restricted pickle reader (pickle_reader.h), so a checkpoint cannot run code.
//
// Throws varen::Error naming the file and the member or storage key on a missing, truncated or
// inconsistent archive, a big-endian checkpoint, or a tensor that reaches past its storage.

#include <string>

#include "varen/model/io/pickle_value.h"
#include "varen/model/io/zip_archive.h"

namespace varen::model {

// The object torch.save wrote (usually a dict of tensors or of dicts of tensors).
PickleValuePtr read_torch_checkpoint(const std::string& path);
PickleValuePtr read_torch_checkpoint(const ZipReader& archive);

}  // namespace varen::model
