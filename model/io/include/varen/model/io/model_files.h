#pragma once
// Finding and loading model files.

#include <string>

#include "varen/model/body_model.h"
#include "varen/model/io/model_preparation.h"

namespace varen::model {

// Loads a model from `path`, choosing the reader by what the path is:
//   a directory        the official VAREN download (VAREN.pkl + varen.pth);
//   *.pkl              an SMPL-family pickle (VAREN, hSMAL, SMAL);
//   *.npz              the toolkit's own model archive (FORMATS.md section 3).
// then prepares it with default options (model_preparation.h: low-resolution prefix, canonical
// frame, landmark rules). The result has passed BodyModel::validate. Throws varen::Error naming
// the file and the key.
BodyModel load_model(const std::string& path);

// load_model with `options` (the --model-axes, --low-res-vertices and --landmark-definitions
// flags), keeping what the preparation found (where the frame and each landmark came from).
PreparedModel load_prepared_model(const std::string& path, const ModelPreparationOptions& options);

// Writes `model` as the toolkit's own .npz archive (atomically). Throws varen::Error on I/O failure.
void save_model_npz(const BodyModel& model, const std::string& path);

// The default model's path: $VAREN_MODEL when set, otherwise the model that tools/setup.sh
// builds (share/models/horse-default/model.npz under the build tree, found relative to the
// running executable, then relative to the compiled-in build directory). Throws varen::Error
// saying how to build it when none exists.
std::string default_model_path();

// `path` when not empty, otherwise default_model_path().
std::string resolve_model_path(const std::string& path);

// The first "<dir>/<relative>" that exists, trying `start` and then each of its parent
// directories up to the root; empty when there is none. default_model_path uses it from the
// executable's directory.
std::string find_in_parents(const std::string& start, const std::string& relative);

}  // namespace varen::model
