#pragma once
// The fingerprint of one item's own inputs (a prototype or a sequence frame), stored as
// metrics.json "inputs" beside the run's fingerprint ("run"): --resume keeps an item only when
// both equal those of the run resuming it (item_files.h read_reusable_item_outputs).
//   "scan_crc32"       the raw scan file's bytes
//   "landmarks_crc32"  the item's landmarks by parsed value (metres, name order), so re-formatting
//                      a landmark file is no change while moving a point is
//   "prototype_crc32"  (frames) the prototype's params.json bytes and personal_shape.npy bytes
//                      when it has one: the files the frame was tracked from, written by the run
//                      itself, so their bytes are canonical
//   "start_crc32"      (frames) the params the frame's fit started from (the last tracked frame's,
//                      or the prototype's before any) and whether it was placed rigidly
//   "dataset_path"     {"root": the dataset root relative to the run's out folder, "scan": the
//                      scan's path relative to the root}: relative, so a dataset and its out
//                      folder moved together still resume, while --out reused for another dataset
//                      does not
// CRC-32s are 8 hex digits (content_hash.h).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "varen/model/body_model.h"
#include "varen/registration/landmarks.h"

namespace varen::tools {

struct ItemInputs {
  std::string scan_crc32;                      // Empty when the scan cannot be read (the item then fails reading it).
  std::string landmarks_crc32;                 // Empty when the landmark file cannot be read (the item then fails).
  std::optional<std::string> prototype_crc32;  // Frames only.
  std::optional<std::string> start_crc32;      // Frames only.
  std::string dataset_root;                    // Relative to the out folder, '/'-separated.
  std::string scan_path;                       // Relative to the dataset root, '/'-separated.
};

nlohmann::json item_inputs_json(const ItemInputs& inputs);

// The inputs of the item of `scan_path` in the dataset at `dataset_root`, for a run writing to
// `out_dir`; prototype_crc32 and start_crc32 are left for the caller. Reads the scan file for its
// CRC; never throws (an unreadable scan gives an empty scan_crc32).
ItemInputs item_inputs(const std::string& dataset_root, const std::string& out_dir, const std::string& scan_path,
                       const registration::Landmarks& landmarks);

// CRC-32 of `landmarks` by value: {name: [x, y, z]} in name order, numbers as shortest round-trip text.
std::string landmarks_crc32(const registration::Landmarks& landmarks);

// CRC-32 of where a tracking fit starts: `start` (betas padded with zeros to the model's count, as
// params.json reads back) and `placed_rigidly`.
std::string start_crc32(const model::Params& start, const model::BodyModel& model, bool placed_rigidly);

// CRC-32 of a prototype's folder `dir`: params.json, then personal_shape.npy when
// `has_personal_shape`. Throws varen::Error naming the file when one cannot be read.
std::string prototype_crc32(const std::string& dir, bool has_personal_shape);

// Why an earlier item with metrics.json "inputs" `recorded` is not of `current`: "dataset path
// changed", "scan changed", "landmarks changed", "prototype changed", "start changed" (the first
// that differs, in this order, so a frame names its own change before one it inherits from the
// prototype or an earlier frame), "no input fingerprint" when `recorded` is not an object; empty
// when they are equal.
std::string inputs_change(const nlohmann::json& recorded, const ItemInputs& current);

}  // namespace varen::tools
