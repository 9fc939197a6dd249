#pragma once
// Writing PyTorch checkpoints in the zip format torch.save uses since PyTorch 1.6, readable by
// torch.load (also with weights_only=True) and by read_torch_checkpoint (torch_checkpoint.h).
//
// The archive holds one folder named after the file's stem (what torch.save names it):
// `<name>/data.pkl` (the object, pickle protocol 2 in the TorchSave dialect of pickle_writer.h:
// every Array value becomes a contiguous tensor over a storage of its own),
// `<name>/byteorder` ("little"), `<name>/data/<key>` (the raw little-endian elements of each
// storage, keys "0", "1", ... in writing order, members in the string order of their keys, stored
// and aligned to 64 bytes as torch.save does) and `<name>/version` ("3\n"). Bytes depend only on
// the object and the name.

#include <string>

#include "varen/model/io/pickle_value.h"

namespace varen::model {

// The checkpoint bytes of `root` under the folder `archive_name`. Throws varen::Error for a value
// the TorchSave dialect cannot hold (pickle_writer.h) or an archive too large for the zip writer.
std::string serialize_torch_checkpoint(const PickleValue& root, const std::string& archive_name);

// Writes serialize_torch_checkpoint(root, <stem of path>) to `path` atomically (nothing is left
// at `path` on failure). Throws varen::Error naming the path.
void write_torch_checkpoint(const std::string& path, const PickleValue& root);

}  // namespace varen::model
