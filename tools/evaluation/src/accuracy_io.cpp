#include "varen/tools/evaluation/accuracy_io.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "varen/model/io/json_fields.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"

namespace varen::tools {
namespace {

using nlohmann::json;
namespace jf = model::json_fields;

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
          {"from_truth", summary_json(s.from_truth)},
          {"from_truth_subset", summary_json(s.from_truth_subset)}};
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
struct Reader {
  std::string source;

  double number(const json& object, const std::string& key, const std::string& path) const {
    return jf::number(jf::member(object, key, path, source), jf::join(path, key), source);
  }
  int integer(const json& object, const std::string& key, const std::string& path) const {
    return jf::integer(jf::member(object, key, path, source), jf::join(path, key), source);
  }
  std::string text(const json& object, const std::string& key, const std::string& path) const {
    return jf::text(jf::member(object, key, path, source), jf::join(path, key), source);
  }

  DistanceStats summary(const json& value, const std::string& path) const {
    DistanceStats s;
    s.mean = number(value, "mean", path);
    s.median = number(value, "median", path);
    s.p95 = number(value, "p95", path);
    s.max = number(value, "max", path);
    s.count = integer(value, "count", path);
    return s;
  }

  std::optional<DistanceStats> optional_summary(const json& object, const std::string& key, const std::string& path) const {
    const json& value = jf::member(object, key, path, source);
    if (value.is_null()) return std::nullopt;
    return summary(value, jf::join(path, key));
  }

  TruthErrors truth(const json& value, const std::string& path) const {
    TruthErrors t;
    t.model_fit = summary(jf::member(value, "model_fit_mm", path, source), jf::join(path, "model_fit_mm"));
    t.refined = optional_summary(value, "refined_mm", path);
    const std::string data_path = jf::join(path, "with_data");
    const json& data = jf::member(value, "with_data", path, source);
    t.with_data_vertices = integer(data, "vertices", data_path);
    t.model_fit_with_data = summary(jf::member(data, "model_fit_mm", data_path, source), jf::join(data_path, "model_fit_mm"));
    t.refined_with_data = optional_summary(data, "refined_mm", data_path);
    return t;
  }

  SurfaceDistance surface(const json& value, const std::string& path) const {
    SurfaceDistance s;
    s.to_truth = summary(jf::member(value, "to_truth", path, source), jf::join(path, "to_truth"));
    s.to_truth_subset = summary(jf::member(value, "to_truth_subset", path, source), jf::join(path, "to_truth_subset"));
    s.from_truth = summary(jf::member(value, "from_truth", path, source), jf::join(path, "from_truth"));
    s.from_truth_subset = summary(jf::member(value, "from_truth_subset", path, source), jf::join(path, "from_truth_subset"));
    return s;
  }

  SurfaceTruthErrors surface_truth(const json& value, const std::string& path) const {
    SurfaceTruthErrors t;
    t.true_vertices = integer(value, "true_vertices", path);
    t.true_samples = integer(value, "true_samples", path);
    t.model_fit = surface(jf::member(value, "model_fit_mm", path, source), jf::join(path, "model_fit_mm"));
    const json& refined = jf::member(value, "refined_mm", path, source);
    if (!refined.is_null()) t.refined = surface(refined, jf::join(path, "refined_mm"));
    return t;
  }

  DriftErrors drift(const json& value, const std::string& path) const {
    DriftErrors d;
    d.reference_frame = text(value, "reference_frame", path);
    d.model_fit = summary(jf::member(value, "model_fit_mm", path, source), jf::join(path, "model_fit_mm"));
    d.refined = optional_summary(value, "refined_mm", path);
    return d;
  }

  FrameEvaluation frame(const json& value, const std::string& path) const {
    FrameEvaluation f;
    f.horse = text(value, "horse", path);
    f.sequence = text(value, "sequence", path);
    f.frame = text(value, "frame", path);
    f.ok = text(value, "status", path) == "ok";
    f.reason = text(value, "reason", path);
    f.flags = jf::texts(jf::member(value, "flags", path, source), jf::join(path, "flags"), source);
    f.mesh_source = text(value, "mesh", path);
    if (f.ok) {
      f.surface.mesh_to_scan = summary(jf::member(value, "mesh_to_scan_mm", path, source), jf::join(path, "mesh_to_scan_mm"));
      f.surface.scan_to_mesh = summary(jf::member(value, "scan_to_mesh_mm", path, source), jf::join(path, "scan_to_mesh_mm"));
      f.surface.chamfer_mm = number(value, "chamfer_mm", path);
    }
    const json& vertex = jf::member(value, "vertex_error_mm", path, source);
    if (!vertex.is_null()) f.vertex_error = summary(vertex, jf::join(path, "vertex_error_mm"));
    const json& truth_errors = jf::member(value, "truth_errors", path, source);
    if (!truth_errors.is_null()) f.truth_errors = truth(truth_errors, jf::join(path, "truth_errors"));
    // An eval.json written before the surface measures has neither key: read as absent.
    if (value.contains("surface_truth") && !value["surface_truth"].is_null())
      f.surface_truth = surface_truth(value["surface_truth"], jf::join(path, "surface_truth"));
    if (value.contains("drift") && !value["drift"].is_null()) f.drift = drift(value["drift"], jf::join(path, "drift"));
    f.ground_truth = text(value, "ground_truth", path);
    return f;
  }

  std::vector<FrameEvaluation> frames(const json& value, const std::string& path) const {
    jf::array(value, path, source);
    std::vector<FrameEvaluation> out;
    for (size_t i = 0; i < value.size(); ++i) out.push_back(frame(value[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }

  GroupSummary group(const json& value, const std::string& path) const {
    GroupSummary g;
    g.frames = integer(value, "frames", path);
    g.ok_frames = integer(value, "ok_frames", path);
    g.failed_frames = integer(value, "failed_frames", path);
    g.chamfer_mm = number(value, "chamfer_mm", path);
    g.mesh_to_scan_mean_mm = number(value, "mesh_to_scan_mean_mm", path);
    g.mesh_to_scan_max_mm = number(value, "mesh_to_scan_max_mm", path);
    g.scan_to_mesh_mean_mm = number(value, "scan_to_mesh_mean_mm", path);
    g.vertex_error_frames = integer(value, "vertex_error_frames", path);
    g.vertex_error_mean_mm = number(value, "vertex_error_mean_mm", path);
    g.vertex_error_max_mm = number(value, "vertex_error_max_mm", path);
    g.refined_frames = integer(value, "refined_frames", path);
    g.with_data_frames = integer(value, "with_data_frames", path);
    g.model_vertex_error_mean_mm = number(value, "model_vertex_error_mean_mm", path);
    g.refined_vertex_error_mean_mm = number(value, "refined_vertex_error_mean_mm", path);
    g.model_with_data_mean_mm = number(value, "model_with_data_mean_mm", path);
    g.refined_with_data_mean_mm = number(value, "refined_with_data_mean_mm", path);
    // An eval.json written before the surface measures has none of these: read as no frames.
    if (value.contains("surface_frames")) {
      g.surface_frames = integer(value, "surface_frames", path);
      g.surface_refined_frames = integer(value, "surface_refined_frames", path);
      g.model_surface = surface(jf::member(value, "model_surface_mm", path, source), jf::join(path, "model_surface_mm"));
      g.refined_surface = surface(jf::member(value, "refined_surface_mm", path, source), jf::join(path, "refined_surface_mm"));
      g.drift_frames = integer(value, "drift_frames", path);
      g.drift_refined_frames = integer(value, "drift_refined_frames", path);
      g.model_drift = summary(jf::member(value, "model_drift_mm", path, source), jf::join(path, "model_drift_mm"));
      g.refined_drift = summary(jf::member(value, "refined_drift_mm", path, source), jf::join(path, "refined_drift_mm"));
    }
    g.worst_frame = text(value, "worst_frame", path);
    g.median_frame = text(value, "median_frame", path);
    return g;
  }
};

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
         "model_drift_median_mm,model_drift_p95_mm,refined_drift_median_mm,refined_drift_p95_mm\n";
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
         "refined_drift_median_mm,refined_drift_p95_mm\n";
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
  json root;
  try {
    root = json::parse(read_file(path));
  } catch (const json::exception& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  const Reader read{path};
  EvaluationResult result;
  const json& subset = jf::member(root, "subset", "", path);
  result.excluded_parts = jf::texts(jf::member(subset, "excluded_parts", "subset", path), "subset.excluded_parts", path);
  result.subset_vertices = read.integer(subset, "vertices", "subset");
  result.coverage_radius_mm = read.number(root, "coverage_radius_mm", "");
  result.ground_truth_dir = read.text(root, "ground_truth", "");
  result.run = read.group(jf::member(root, "run", "", path), "run");
  const json& prototypes = jf::member(root, "prototypes", "", path);
  result.prototype_summary = read.group(jf::member(prototypes, "summary", "prototypes", path), "prototypes.summary");
  result.prototypes = read.frames(jf::member(prototypes, "frames", "prototypes", path), "prototypes.frames");
  const json& sequences = jf::array(jf::member(root, "sequences", "", path), "sequences", path);
  for (size_t i = 0; i < sequences.size(); ++i) {
    const std::string key = "sequences[" + std::to_string(i) + "]";
    SequenceEvaluation sequence;
    sequence.horse = read.text(sequences[i], "horse", key);
    sequence.sequence = read.text(sequences[i], "sequence", key);
    sequence.summary = read.group(jf::member(sequences[i], "summary", key, path), key + ".summary");
    sequence.frames = read.frames(jf::member(sequences[i], "frames", key, path), key + ".frames");
    result.sequences.push_back(std::move(sequence));
  }
  result.notes = jf::texts(jf::member(root, "notes", "", path), "notes", path);
  return result;
}

}  // namespace varen::tools
