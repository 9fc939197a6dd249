#pragma once
// The toolkit's own model archive: one .npz readable with plain numpy.load, every array in
// C order, float64 / int32 / int64 / unicode. The key layout is the "Model archive" section of
// docs/FORMATS.md. save_model_npz (model_files.h) writes it; load_model reads it by extension.

#include <map>
#include <string>

#include "varen/model/body_model.h"
#include "varen/model/io/ndarray.h"

namespace varen::model {

// Version written into meta.format_version; readers refuse newer archives.
inline constexpr int kModelArchiveVersion = 1;

// The arrays save_model_npz writes, keyed as in docs/FORMATS.md. Sparse matrices are written
// dense (J_regressor J x V, weights V x J). Does not validate `model`.
std::map<std::string, NdArray> model_to_npz_arrays(const BodyModel& model);

// The model held by `arrays` (as read_npz returns them). Checks every key's presence, dtype,
// shape and finiteness, then BodyModel::validate. Throws varen::Error naming `source` and the key.
// J_regressor and weights become sparse, exact zeros dropped.
BodyModel model_from_npz_arrays(const std::map<std::string, NdArray>& arrays, const std::string& source);

// read_npz(path) then model_from_npz_arrays(..., path).
BodyModel load_model_npz(const std::string& path);

}  // namespace varen::model
