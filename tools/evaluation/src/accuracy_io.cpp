#include "varen/tools/evaluation/accuracy_io.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "varen/model/io/atomic_file.h"
#include "varen/model/io/json_config.h"
#include "varen/model/error.h"

namespace varen::tools {
namespace {

using nlohmann::json;
using model::JsonField;

json summary_json(const DistanceStats& s) {
  return {{"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}, {"count", s.count}};
}

json optional_summary_json(const std::optional<DistanceStats>& s) { return s ? summary_json(*s) : json(nullptr); }

json truth_json(const TruthErrors& t) {
  return {{"model_fit_mm", summary_json(t.model_fit)},
          {"refined_mm", optional_summary_json(t.refined)},
          {"with_data",
           {{"vertices", t.with_data_vertices},
            {"model_fit_mm", summary_json(t.model_fit_with_data)},
            {"refined_mm", optional_summary_json(t.refined_with_data)}}}};
}

json frame_json(const FrameEvaluation& frame) {
  json out = {{"horse", frame.horse},   {"sequence", frame.sequence},
              {"frame", frame.frame},   {"status", frame.ok ? "ok" : "failed"},
              {"reason", frame.reason}, {"flags", frame.flags},
              {"mesh", frame.mesh_source}};
  if (frame.ok) {
    out["mesh_to_scan_mm"] = summary_json(frame.surface.mesh_to_scan);
    out["scan_to_mesh_mm"] = summary_json(frame.surface.scan_to_mesh);
    out["chamfer_mm"] = frame.surface.chamfer_mm;
  }
  out["vertex_error_mm"] = frame.vertex_error ? summary_json(*frame.vertex_error) : json(nullptr);
  out["truth_errors"] = frame.truth_errors ? truth_json(*frame.truth_errors) : json(nullptr);
  out["ground_truth"] = frame.ground_truth;
  return out;
}

json group_json(const GroupSummary& g) {
  return {{"frames", g.frames},
          {"ok_frames", g.ok_frames},
          {"failed_frames", g.failed_frames},
          {"chamfer_mm", g.chamfer_mm},
          {"mesh_to_scan_mean_mm", g.mesh_to_scan_mean_mm},
          {"mesh_to_scan_max_mm", g.mesh_to_scan_max_mm},
          {"scan_to_mesh_mean_mm", g.scan_to_mesh_mean_mm},
          {"vertex_error_frames", g.vertex_error_frames},
          {"vertex_error_mean_mm", g.vertex_error_mean_mm},
          {"vertex_error_max_mm", g.vertex_error_max_mm},
          {"refined_frames", g.refined_frames},
          {"with_data_frames", g.with_data_frames},
          {"model_vertex_error_mean_mm", g.model_vertex_error_mean_mm},
          {"refined_vertex_error_mean_mm", g.refined_vertex_error_mean_mm},
          {"model_with_data_mean_mm", g.model_with_data_mean_mm},
          {"refined_with_data_mean_mm", g.refined_with_data_mean_mm},
          {"worst_frame", g.worst_frame},
          {"median_frame", g.median_frame}};
}

// Readers of the same objects, strict: eval.json is ours, so anything off is an error.
DistanceStats summary(const JsonField& value) {
  DistanceStats s;
  s.mean = value["mean"].number();
  s.median = value["median"].number();
  s.p95 = value["p95"].number();
  s.max = value["max"].number();
  s.count = value["count"].integer();
  return s;
}

std::optional<DistanceStats> optional_summary(const JsonField& value) {
  if (value.value().is_null()) return std::nullopt;
  return summary(value);
}

TruthErrors truth(const JsonField& value) {
  TruthErrors t;
  t.model_fit = summary(value["model_fit_mm"]);
  t.refined = optional_summary(value["refined_mm"]);
  const JsonField data = value["with_data"];
  t.with_data_vertices = data["vertices"].integer();
  t.model_fit_with_data = summary(data["model_fit_mm"]);
  t.refined_with_data = optional_summary(data["refined_mm"]);
  return t;
}

FrameEvaluation frame(const JsonField& value) {
  FrameEvaluation f;
  f.horse = value["horse"].text();
  f.sequence = value["sequence"].text();
  f.frame = value["frame"].text();
  f.ok = value["status"].text() == "ok";
  f.reason = value["reason"].text();
  f.flags = value["flags"].texts();
  f.mesh_source = value["mesh"].text();
  if (f.ok) {
    f.surface.mesh_to_scan = summary(value["mesh_to_scan_mm"]);
    f.surface.scan_to_mesh = summary(value["scan_to_mesh_mm"]);
    f.surface.chamfer_mm = value["chamfer_mm"].number();
  }
  f.vertex_error = optional_summary(value["vertex_error_mm"]);
  const JsonField truth_errors = value["truth_errors"];
  if (!truth_errors.value().is_null()) f.truth_errors = truth(truth_errors);
  f.ground_truth = value["ground_truth"].text();
  return f;
}

std::vector<FrameEvaluation> frames(const JsonField& value) {
  std::vector<FrameEvaluation> out;
  for (const JsonField& item : value.elements()) out.push_back(frame(item));
  return out;
}

GroupSummary group(const JsonField& value) {
  GroupSummary g;
  g.frames = value["frames"].integer();
  g.ok_frames = value["ok_frames"].integer();
  g.failed_frames = value["failed_frames"].integer();
  g.chamfer_mm = value["chamfer_mm"].number();
  g.mesh_to_scan_mean_mm = value["mesh_to_scan_mean_mm"].number();
  g.mesh_to_scan_max_mm = value["mesh_to_scan_max_mm"].number();
  g.scan_to_mesh_mean_mm = value["scan_to_mesh_mean_mm"].number();
  g.vertex_error_frames = value["vertex_error_frames"].integer();
  g.vertex_error_mean_mm = value["vertex_error_mean_mm"].number();
  g.vertex_error_max_mm = value["vertex_error_max_mm"].number();
  g.refined_frames = value["refined_frames"].integer();
  g.with_data_frames = value["with_data_frames"].integer();
  g.model_vertex_error_mean_mm = value["model_vertex_error_mean_mm"].number();
  g.refined_vertex_error_mean_mm = value["refined_vertex_error_mean_mm"].number();
  g.model_with_data_mean_mm = value["model_with_data_mean_mm"].number();
  g.refined_with_data_mean_mm = value["refined_with_data_mean_mm"].number();
  g.worst_frame = value["worst_frame"].text();
  g.median_frame = value["median_frame"].text();
  return g;
}

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string mm(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4f", value);
  return buffer;
}

void csv_row(std::ostringstream& out, const FrameEvaluation& f) {
  std::string flags;
  for (const std::string& flag : f.flags) flags += (flags.empty() ? "" : ";") + flag;
  out << csv_cell(f.horse) << ',' << csv_cell(f.sequence) << ',' << csv_cell(f.frame) << ',' << (f.ok ? "ok" : "failed")
      << ',' << f.mesh_source << ',';
  if (f.ok) {
    out << mm(f.surface.chamfer_mm) << ',' << mm(f.surface.mesh_to_scan.mean) << ',' << mm(f.surface.mesh_to_scan.median)
        << ',' << mm(f.surface.mesh_to_scan.max) << ',' << mm(f.surface.scan_to_mesh.mean) << ',';
  } else {
    out << ",,,,,";
  }
  if (f.vertex_error) {
    out << mm(f.vertex_error->mean) << ',' << mm(f.vertex_error->max);
  } else {
    out << ',';
  }
  if (const std::optional<TruthErrors>& t = f.truth_errors) {
    out << ',' << mm(t->model_fit.mean) << ',' << (t->refined ? mm(t->refined->mean) : "") << ',' << t->with_data_vertices
        << ',' << (t->with_data_vertices > 0 ? mm(t->model_fit_with_data.mean) : "") << ','
        << (t->refined_with_data && t->with_data_vertices > 0 ? mm(t->refined_with_data->mean) : "");
  } else {
    out << ",,,,,";
  }
  out << ',' << csv_cell(flags) << ',' << csv_cell(f.reason) << '\n';
}

}  // namespace

json evaluation_json(const EvaluationResult& result) {
  json prototypes = json::array();
  for (const FrameEvaluation& frame : result.prototypes) prototypes.push_back(frame_json(frame));
  json sequences = json::array();
  for (const SequenceEvaluation& sequence : result.sequences) {
    json frames = json::array();
    for (const FrameEvaluation& frame : sequence.frames) frames.push_back(frame_json(frame));
    sequences.push_back({{"horse", sequence.horse},
                         {"sequence", sequence.sequence},
                         {"summary", group_json(sequence.summary)},
                         {"frames", frames}});
  }
  return {{"units", "mm"},
          {"chamfer", "(mean scan-to-mesh + mean mesh-to-scan) / 2"},
          {"subset", {{"excluded_parts", result.excluded_parts}, {"vertices", result.subset_vertices}}},
          {"coverage_radius_mm", result.coverage_radius_mm},
          {"ground_truth", result.ground_truth_dir},
          {"run", group_json(result.run)},
          {"prototypes", {{"summary", group_json(result.prototype_summary)}, {"frames", prototypes}}},
          {"sequences", sequences},
          {"notes", result.notes}};
}

std::string evaluation_csv(const EvaluationResult& result) {
  std::ostringstream out;
  out << "horse,sequence,frame,status,mesh,chamfer_mm,mesh_to_scan_mean_mm,mesh_to_scan_median_mm,"
         "mesh_to_scan_max_mm,scan_to_mesh_mean_mm,vertex_error_mean_mm,vertex_error_max_mm,"
         "model_vertex_error_mean_mm,refined_vertex_error_mean_mm,with_data_vertices,model_with_data_mean_mm,"
         "refined_with_data_mean_mm,flags,reason\n";
  for (const FrameEvaluation& frame : result.prototypes) csv_row(out, frame);
  for (const SequenceEvaluation& sequence : result.sequences) {
    for (const FrameEvaluation& frame : sequence.frames) csv_row(out, frame);
  }
  return out.str();
}

std::string evaluation_summary_csv(const EvaluationResult& result) {
  std::ostringstream out;
  out << "horse,sequence,frames,ok_frames,failed_frames,chamfer_mm,mesh_to_scan_mean_mm,mesh_to_scan_max_mm,"
         "scan_to_mesh_mean_mm,vertex_error_frames,vertex_error_mean_mm,vertex_error_max_mm,refined_frames,"
         "model_vertex_error_mean_mm,refined_vertex_error_mean_mm,with_data_frames,model_with_data_mean_mm,"
         "refined_with_data_mean_mm,worst_frame,median_frame\n";
  const auto row = [&](const std::string& horse, const std::string& name, const GroupSummary& g) {
    out << csv_cell(horse) << ',' << csv_cell(name) << ',' << g.frames << ',' << g.ok_frames << ',' << g.failed_frames << ',';
    if (g.ok_frames > 0) {
      out << mm(g.chamfer_mm) << ',' << mm(g.mesh_to_scan_mean_mm) << ',' << mm(g.mesh_to_scan_max_mm) << ','
          << mm(g.scan_to_mesh_mean_mm) << ',';
    } else {
      out << ",,,,";
    }
    out << g.vertex_error_frames << ',';
    if (g.vertex_error_frames > 0) {
      out << mm(g.vertex_error_mean_mm) << ',' << mm(g.vertex_error_max_mm) << ',' << g.refined_frames << ','
          << mm(g.model_vertex_error_mean_mm) << ',' << (g.refined_frames > 0 ? mm(g.refined_vertex_error_mean_mm) : "")
          << ',' << g.with_data_frames << ',' << (g.with_data_frames > 0 ? mm(g.model_with_data_mean_mm) : "") << ','
          << (g.with_data_frames > 0 && g.refined_frames > 0 ? mm(g.refined_with_data_mean_mm) : "");
    } else {
      out << ",," << g.refined_frames << ",,," << g.with_data_frames << ",,";
    }
    out << ',' << csv_cell(g.worst_frame) << ',' << csv_cell(g.median_frame) << '\n';
  };
  for (const SequenceEvaluation& sequence : result.sequences) row(sequence.horse, sequence.sequence, sequence.summary);
  row("", "prototypes", result.prototype_summary);
  row("", "run", result.run);
  return out.str();
}

void write_evaluation(const std::string& out_dir, const EvaluationResult& result) {
  const std::filesystem::path dir(out_dir);
  const std::string json_text = evaluation_json(result).dump(2) + "\n";
  const std::string csv_text = evaluation_csv(result);
  const std::string summary_text = evaluation_summary_csv(result);
  write_file_atomically((dir / "eval.json").string(), json_text);
  write_file_atomically((dir / "eval.csv").string(), csv_text);
  write_file_atomically((dir / "eval-summary.csv").string(), summary_text);
}

EvaluationResult read_evaluation_json(const std::string& path) {
  const json document = model::read_json_file(path);
  const JsonField root(document, path);
  EvaluationResult result;
  const JsonField subset = root["subset"];
  result.excluded_parts = subset["excluded_parts"].texts();
  result.subset_vertices = subset["vertices"].integer();
  result.coverage_radius_mm = root["coverage_radius_mm"].number();
  result.ground_truth_dir = root["ground_truth"].text();
  result.run = group(root["run"]);
  const JsonField prototypes = root["prototypes"];
  result.prototype_summary = group(prototypes["summary"]);
  result.prototypes = frames(prototypes["frames"]);
  for (const JsonField& item : root["sequences"].elements()) {
    SequenceEvaluation sequence;
    sequence.horse = item["horse"].text();
    sequence.sequence = item["sequence"].text();
    sequence.summary = group(item["summary"]);
    sequence.frames = frames(item["frames"]);
    result.sequences.push_back(std::move(sequence));
  }
  result.notes = root["notes"].texts();
  return result;
}

}  // namespace varen::tools
