#include "varen/tools/evaluation/accuracy_io.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/json_config.h"

namespace varen::tools {
namespace {

using model::JsonField;
using nlohmann::json;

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

json surface_json(const SurfaceDistance& s) {
  return {{"to_truth", summary_json(s.to_truth)},
          {"to_truth_subset", summary_json(s.to_truth_subset)},
          {"to_truth_seen", summary_json(s.to_truth_seen)},
          {"from_truth", summary_json(s.from_truth)},
          {"from_truth_subset", summary_json(s.from_truth_subset)},
          {"from_truth_seen", summary_json(s.from_truth_seen)}};
}

json surface_truth_json(const SurfaceTruthErrors& t) {
  return {{"true_vertices", t.true_vertices},
          {"true_samples", t.true_samples},
          {"model_fit_mm", surface_json(t.model_fit)},
          {"refined_mm", t.refined ? surface_json(*t.refined) : json(nullptr)}};
}

json drift_json(const DriftErrors& d) {
  return {{"reference_frame", d.reference_frame},
          {"model_fit_mm", summary_json(d.model_fit)},
          {"refined_mm", optional_summary_json(d.refined)}};
}

json frame_json(const FrameEvaluation& frame) {
  json out = {{"horse", frame.horse},     {"sequence", frame.sequence},
              {"frame", frame.frame},     {"status", frame.ok ? "ok" : "failed"},
              {"reason", frame.reason},   {"flags", frame.flags},
              {"mesh", frame.mesh_source}};
  if (frame.ok) {
    out["scan"] = frame.scan_source;
    out["mesh_to_scan_mm"] = summary_json(frame.surface.mesh_to_scan);
    out["scan_to_mesh_mm"] = summary_json(frame.surface.scan_to_mesh);
    out["chamfer_mm"] = frame.surface.chamfer_mm;
  }
  out["vertex_error_mm"] = frame.vertex_error ? summary_json(*frame.vertex_error) : json(nullptr);
  out["truth_errors"] = frame.truth_errors ? truth_json(*frame.truth_errors) : json(nullptr);
  out["surface_truth"] = frame.surface_truth ? surface_truth_json(*frame.surface_truth) : json(nullptr);
  out["drift"] = frame.drift ? drift_json(*frame.drift) : json(nullptr);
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
          {"surface_frames", g.surface_frames},
          {"surface_refined_frames", g.surface_refined_frames},
          {"model_surface_mm", surface_json(g.model_surface)},
          {"refined_surface_mm", surface_json(g.refined_surface)},
          {"drift_frames", g.drift_frames},
          {"drift_refined_frames", g.drift_refined_frames},
          {"model_drift_mm", summary_json(g.model_drift)},
          {"refined_drift_mm", summary_json(g.refined_drift)},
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

SurfaceDistance surface(const JsonField& value) {
  SurfaceDistance s;
  s.to_truth = summary(value["to_truth"]);
  s.to_truth_subset = summary(value["to_truth_subset"]);
  s.from_truth = summary(value["from_truth"]);
  s.from_truth_subset = summary(value["from_truth_subset"]);
  // An evaluation written before these were measured has neither: their counts stay 0.
  if (value.has("to_truth_seen")) s.to_truth_seen = summary(value["to_truth_seen"]);
  if (value.has("from_truth_seen")) s.from_truth_seen = summary(value["from_truth_seen"]);
  return s;
}

SurfaceTruthErrors surface_truth(const JsonField& value) {
  SurfaceTruthErrors t;
  t.true_vertices = value["true_vertices"].integer();
  t.true_samples = value["true_samples"].integer();
  t.model_fit = surface(value["model_fit_mm"]);
  const JsonField refined = value["refined_mm"];
  if (!refined.value().is_null()) t.refined = surface(refined);
  return t;
}

DriftErrors drift(const JsonField& value) {
  DriftErrors d;
  d.reference_frame = value["reference_frame"].text();
  d.model_fit = summary(value["model_fit_mm"]);
  d.refined = optional_summary(value["refined_mm"]);
  return d;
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
    // An eval.json without "scan" measured scan.ply.
    f.scan_source = value.has("scan") ? value["scan"].text() : "post-cleaned";
    f.surface.mesh_to_scan = summary(value["mesh_to_scan_mm"]);
    f.surface.scan_to_mesh = summary(value["scan_to_mesh_mm"]);
    f.surface.chamfer_mm = value["chamfer_mm"].number();
  }
  f.vertex_error = optional_summary(value["vertex_error_mm"]);
  const JsonField truth_errors = value["truth_errors"];
  if (!truth_errors.value().is_null()) f.truth_errors = truth(truth_errors);
  // An eval.json written before the surface measures has neither key: read as absent.
  if (value.has("surface_truth") && !value["surface_truth"].value().is_null())
    f.surface_truth = surface_truth(value["surface_truth"]);
  if (value.has("drift") && !value["drift"].value().is_null()) f.drift = drift(value["drift"]);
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
  // An eval.json written before the surface measures has none of these: read as no frames.
  if (value.has("surface_frames")) {
    g.surface_frames = value["surface_frames"].integer();
    g.surface_refined_frames = value["surface_refined_frames"].integer();
    g.model_surface = surface(value["model_surface_mm"]);
    g.refined_surface = surface(value["refined_surface_mm"]);
    g.drift_frames = value["drift_frames"].integer();
    g.drift_refined_frames = value["drift_refined_frames"].integer();
    g.model_drift = summary(value["model_drift_mm"]);
    g.refined_drift = summary(value["refined_drift_mm"]);
  }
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

// The whole horse's surface distances where the scan saw it, both ways (empty cells: not measured).
void seen_csv_cells(std::ostringstream& out, const std::optional<SurfaceDistance>& s) {
  const bool measured = s && s->to_truth_seen.count > 0;
  out << ',' << (measured ? mm(s->to_truth_seen.mean) : "") << ',' << (measured ? mm(s->from_truth_seen.mean) : "");
}

// The surface-truth and drift columns of a frame, after the older columns so their positions stay.
void surface_csv_cells(std::ostringstream& out, const FrameEvaluation& f) {
  const auto cells = [&](const std::optional<SurfaceDistance>& s) {
    if (s) {
      out << ',' << mm(s->to_truth_subset.mean) << ',' << mm(s->to_truth_subset.p95) << ','
          << mm(s->from_truth_subset.mean) << ',' << mm(s->from_truth_subset.p95) << ',' << mm(s->to_truth.mean) << ','
          << mm(s->from_truth.mean);
    } else {
      out << ",,,,,,";
    }
  };
  const std::optional<SurfaceTruthErrors>& t = f.surface_truth;
  out << ',' << (t ? std::to_string(t->true_vertices) : "");
  cells(t ? std::optional<SurfaceDistance>(t->model_fit) : std::nullopt);
  cells(t ? t->refined : std::nullopt);
  const auto drift = [&](const std::optional<DistanceStats>& d) {
    out << ',' << (d ? mm(d->median) : "") << ',' << (d ? mm(d->p95) : "");
  };
  drift(f.drift ? std::optional<DistanceStats>(f.drift->model_fit) : std::nullopt);
  drift(f.drift ? f.drift->refined : std::nullopt);
  seen_csv_cells(out, t ? std::optional<SurfaceDistance>(t->model_fit) : std::nullopt);
  seen_csv_cells(out, t ? t->refined : std::nullopt);
}

void csv_row(std::ostringstream& out, const FrameEvaluation& f) {
  std::string flags;
  for (const std::string& flag : f.flags) flags += (flags.empty() ? "" : ";") + flag;
  out << csv_cell(f.horse) << ',' << csv_cell(f.sequence) << ',' << csv_cell(f.frame) << ',' << (f.ok ? "ok" : "failed")
      << ',' << f.mesh_source << ',';
  if (f.ok) {
    out << mm(f.surface.chamfer_mm) << ',' << mm(f.surface.mesh_to_scan.mean) << ','
        << mm(f.surface.mesh_to_scan.median) << ',' << mm(f.surface.mesh_to_scan.max) << ','
        << mm(f.surface.scan_to_mesh.mean) << ',';
  } else {
    out << ",,,,,";
  }
  if (f.vertex_error) {
    out << mm(f.vertex_error->mean) << ',' << mm(f.vertex_error->max);
  } else {
    out << ',';
  }
  if (const std::optional<TruthErrors>& t = f.truth_errors) {
    out << ',' << mm(t->model_fit.mean) << ',' << (t->refined ? mm(t->refined->mean) : "") << ','
        << t->with_data_vertices << ',' << (t->with_data_vertices > 0 ? mm(t->model_fit_with_data.mean) : "") << ','
        << (t->refined_with_data && t->with_data_vertices > 0 ? mm(t->refined_with_data->mean) : "");
  } else {
    out << ",,,,,";
  }
  out << ',' << csv_cell(flags) << ',' << csv_cell(f.reason);
  surface_csv_cells(out, f);
  out << '\n';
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
         "refined_with_data_mean_mm,flags,reason,true_vertices,"
         "model_to_truth_mean_mm,model_to_truth_p95_mm,model_from_truth_mean_mm,model_from_truth_p95_mm,"
         "model_to_truth_all_mean_mm,model_from_truth_all_mean_mm,"
         "refined_to_truth_mean_mm,refined_to_truth_p95_mm,refined_from_truth_mean_mm,refined_from_truth_p95_mm,"
         "refined_to_truth_all_mean_mm,refined_from_truth_all_mean_mm,"
         "model_drift_median_mm,model_drift_p95_mm,refined_drift_median_mm,refined_drift_p95_mm,"
         "model_to_truth_seen_mean_mm,model_from_truth_seen_mean_mm,refined_to_truth_seen_mean_mm,"
         "refined_from_truth_seen_mean_mm\n";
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
         "refined_with_data_mean_mm,worst_frame,median_frame,surface_frames,"
         "model_to_truth_mean_mm,model_to_truth_p95_mm,model_from_truth_mean_mm,model_from_truth_p95_mm,"
         "surface_refined_frames,"
         "refined_to_truth_mean_mm,refined_to_truth_p95_mm,refined_from_truth_mean_mm,refined_from_truth_p95_mm,"
         "drift_frames,model_drift_median_mm,model_drift_p95_mm,drift_refined_frames,"
         "refined_drift_median_mm,refined_drift_p95_mm,model_to_truth_seen_mean_mm,model_from_truth_seen_mean_mm,"
         "refined_to_truth_seen_mean_mm,refined_from_truth_seen_mean_mm\n";
  const auto row = [&](const std::string& horse, const std::string& name, const GroupSummary& g) {
    out << csv_cell(horse) << ',' << csv_cell(name) << ',' << g.frames << ',' << g.ok_frames << ',' << g.failed_frames
        << ',';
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
    out << ',' << csv_cell(g.worst_frame) << ',' << csv_cell(g.median_frame);
    // Group surface and drift columns: means of the per-frame subset means and p95s.
    const auto surface = [&](int frames, const SurfaceDistance& s) {
      out << ',' << frames;
      if (frames > 0) {
        out << ',' << mm(s.to_truth_subset.mean) << ',' << mm(s.to_truth_subset.p95) << ','
            << mm(s.from_truth_subset.mean) << ',' << mm(s.from_truth_subset.p95);
      } else {
        out << ",,,,";
      }
    };
    surface(g.surface_frames, g.model_surface);
    surface(g.surface_refined_frames, g.refined_surface);
    const auto drift = [&](int frames, const DistanceStats& d) {
      out << ',' << frames << ',' << (frames > 0 ? mm(d.median) : "") << ',' << (frames > 0 ? mm(d.p95) : "");
    };
    drift(g.drift_frames, g.model_drift);
    drift(g.drift_refined_frames, g.refined_drift);
    seen_csv_cells(out, g.surface_frames > 0 ? std::optional<SurfaceDistance>(g.model_surface) : std::nullopt);
    seen_csv_cells(out,
                   g.surface_refined_frames > 0 ? std::optional<SurfaceDistance>(g.refined_surface) : std::nullopt);
    out << '\n';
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
