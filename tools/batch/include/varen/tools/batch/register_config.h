#pragma once
// The run config of `varen register` (share/configs/register.json; docs/FORMATS.md "Batch outputs"):
//
//   { "prototype_schedule": "prototype.json" | { ...a schedule... },   registration/schedule.h
//     "tracking_schedule":  "tracking.json"  | { ... },                 paths relative to this file;
//                                      a fit its schedule's "acceptance" refuses has diverged:
//                                      the item fails (registration/fit_acceptance.h)
//     "scan_points": 20000,            points of every cleaned scan (cleaning/resampling.h)
//     "clean_seed": 0,                 seed of the resampling
//     "postclean_config": "postclean.json",    boxes of the post-cleaning (cleaning/box_postclean.h)
//     "refine_config": "refine.json",          model-free refinement of each tracked frame (registration/refine.h)
//     "quality_config": "quality.json",        part coverage and missing-part flags (registration/frame_quality.h)
//     "personal_shape_config": "personal_shape.json",  refinement of each prototype into its personal
//                                      shape (registration/personal_shape_fit.h); null: no personal shape
//     "personal_shape_above_mm": 3,    only a prototype whose model fit's mean scan-to-mesh distance
//                                      exceeds it gets one (the shape space reaches the others)
//     "personal_shape_landmark_reach_mm": 40,  a horse with a personal shape has each landmark its
//                                      prototype annotates at the vertex of its prototype fit nearest
//                                      the annotation, when within this; 0: the model's vertices
//                                      (registration/landmark_placement.h)
//     "far_point_mm": 20,              a cleaned scan point farther from the model fit is unreached
//     "max_far_fraction": 0.03,        a frame with a larger share of them is flagged fit_misses_scan
//     "withheld_flags": ["missing_part", "scan_far_from_mesh", "fit_misses_scan", "too_few_points"],
//                                      frames carrying one stay out of alignments.npz
//     "export_flagged": false }        true: export them anyway (too_few_points still cannot)
//                                      (export_screening.h)
//
// Every key is optional (the values above are the defaults); "description" is free text.

#include <cstdint>
#include <optional>
#include <string>

#include "varen/cleaning/box_postclean.h"
#include "varen/model/body_model.h"
#include "varen/registration/frame_quality.h"
#include "varen/registration/landmark_placement.h"
#include "varen/registration/refine.h"
#include "varen/registration/schedule.h"
#include "varen/tools/batch/export_screening.h"

namespace varen::tools {

struct RegisterConfig {
  std::string source;  // The run config's path.
  registration::Schedule prototype;
  registration::Schedule tracking;
  std::string prototype_source;  // File the schedule came from, or "<source>:prototype_schedule" when inline.
  std::string tracking_source;
  int scan_points = 20000;
  std::uint64_t clean_seed = 0;
  cleaning::PostcleanOptions postclean;
  std::string postclean_source;
  registration::RefineOptions refine;
  std::string refine_source;
  registration::QualityConfig quality;
  std::string quality_source;
  // The refinement of each prototype into its personal shape; absent when the config sets
  // "personal_shape_config" to null (prototypes and frames then use the model's shape space only).
  std::optional<registration::RefineOptions> personal_shape;
  std::string personal_shape_source;  // Empty when absent.
  double personal_shape_above_mm = 3.0;
  // 0: landmarks stay at the model's vertices.
  double personal_shape_landmark_reach_mm = registration::LandmarkPlacementOptions{}.max_annotation_distance_mm;
  ExportScreening screening;  // Which frames the training export withholds.
  // CRC-32 (hex) of each schedule's JSON (parsed and re-serialised, so formatting does not
  // count) and of everything above together: outputs carry `hash`, and --resume trusts only
  // outputs with the same one.
  std::string prototype_hash;
  std::string tracking_hash;
  std::string postclean_hash;  // Of the post-cleaning config file's bytes.
  std::string refine_hash;     // Of the refinement config file's bytes.
  std::string quality_hash;    // Of the quality config file's bytes.
  std::string personal_shape_hash;  // Of the personal shape config file's bytes, or "none".
  std::string hash;
};

// Reads the run config at `path` (empty: the shipped share/configs/register.json) and the
// schedules it names, checked against `model`. Throws varen::Error naming the file and the key.
RegisterConfig read_register_config(const std::string& path, const model::BodyModel& model);

// share/configs/register.json in the source tree.
std::string shipped_register_config_path();

}  // namespace varen::tools
