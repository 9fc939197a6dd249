#pragma once
// The evaluation's files (schema: docs/FORMATS.md "Evaluation outputs"):
//   OUT/eval.json   run, prototype and per-sequence summaries and every frame, distances in mm;
//   OUT/eval.csv    one row per frame (prototypes first, sequence empty), for spreadsheets;
//   OUT/eval-summary.csv  one row per sequence, then the prototypes' and the run's summaries.

#include <nlohmann/json.hpp>
#include <string>

#include "varen/tools/evaluation/accuracy.h"

namespace varen::tools {

nlohmann::json evaluation_json(const EvaluationResult& result);

// The CSV text: a header line, then one line per frame, numbers in mm with 4 decimals, empty
// cells for what was not measured (failed frames, vertex errors without ground truth).
std::string evaluation_csv(const EvaluationResult& result);

// The summary CSV text: a header line, one line per sequence ("horse,sequence,..."), then
// "prototypes" and "run" lines with the horse empty; GroupSummary's fields, mm with 4 decimals.
std::string evaluation_summary_csv(const EvaluationResult& result);

// Writes `out_dir`/eval.json, eval.csv and eval-summary.csv, each atomically. Throws varen::Error naming
// the file that could not be written.
void write_evaluation(const std::string& out_dir, const EvaluationResult& result);

// Reads an eval.json written by write_evaluation. Throws varen::Error naming the file and the key
// for invalid JSON or a missing or mistyped field.
EvaluationResult read_evaluation_json(const std::string& path);

}  // namespace varen::tools
