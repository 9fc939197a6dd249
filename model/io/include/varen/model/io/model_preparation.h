#pragma once
// What happens to a model after its file is read and before any step uses it:
//   1. the low-resolution prefix: `low_res_vertices` when given, else the file's, else the
//      prefix of a known layout (share/configs/model_conventions.json "low_res_prefix": the
//      official VAREN's 3647 of 13873); triangles over it are derived when the file has none
//      (model/low_res_faces.h);
//   2. the frame: `axes` when given, else the archive's meta "axes", else detected from the
//      skeleton (model_conventions.json "axes"), else the canonical frame assumed; the model is
//      rotated into the canonical frame (model/model_frame.h);
//   3. the landmarks: the model's own, plus the rules of share/configs/landmarks.json for the
//      names it lacks (or the rules of `landmark_definitions`, which replace the model's own);
//      a model whose frame was only assumed gets the vertex rules alone, since the others are
//      directions in the canonical frame.
// Schemas: docs/FORMATS.md "Model conventions" and "Landmark definitions".

#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/landmark_rules.h"

namespace varen::model {

struct ModelPreparationOptions {
  int low_res_vertices = 0;          // > 0: the low-resolution prefix size (--low-res-vertices).
  std::string axes;                  // "x-forward,z-up" (--model-axes); empty: declared or detected.
  std::string landmark_definitions;  // A landmark definitions file (--landmark-definitions); empty: the shipped one.
  std::string conventions_path;      // Empty: share/configs/model_conventions.json.
};

struct PreparedModel {
  BodyModel model;
  std::string axes_origin;  // "option", "file" (meta "axes"), "detected" or "assumed".
  std::map<std::string, LandmarkOrigin> landmark_origins;
  std::vector<std::string> skipped_landmarks;  // Rules naming what the model lacks (landmark_rules.h), one line each.
  // The frame was only assumed, so the extreme and near rules were not tried (not a warning: a
  // model without a horse's skeleton has no use for them; --model-axes makes them apply).
  bool direction_rules_skipped = false;
  std::string landmark_rules_path;             // The definitions file the rules came from.
};

// Applies steps 1-3 to `model`, read from `source`. Throws varen::Error naming `source` (a
// prefix outside [1, V], a frame not near a signed axis permutation) or the config file at fault.
PreparedModel prepare_model(BodyModel model, const std::string& source, const ModelPreparationOptions& options);

// share/configs/model_conventions.json and share/configs/landmarks.json in the source tree.
std::string shipped_model_conventions_path();
std::string shipped_landmark_rules_path();

// The rules of a landmark definitions file (docs/FORMATS.md "Landmark definitions"). Throws
// varen::Error naming the file and the key.
std::vector<LandmarkRule> read_landmark_rules(const std::string& path);

// Writes `model`'s landmarks as a landmark definitions file that read_landmark_rules reads back:
// one vertex rule per landmark, naming the model and its vertex. Atomic.
void write_landmark_definitions(const std::string& path, const BodyModel& model);

// The same with `landmarks` (name -> vertex id of `model`) in place of the model's own.
void write_landmark_definitions(const std::string& path, const BodyModel& model,
                                const std::map<std::string, int>& landmarks);

}  // namespace varen::model
