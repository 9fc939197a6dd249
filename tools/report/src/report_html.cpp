#include "varen/tools/report/report_html.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/model/io/mesh_io.h"
#include "varen/tools/render/png.h"
#include "varen/tools/report/base64.h"
#include "varen/tools/report/learning_tables.h"
#include "varen/tools/report/svg_plot.h"

namespace varen::tools {
namespace {

const char* const kStyle = R"(body { font-family: sans-serif; margin: 24px; color: #222; max-width: 1300px; }
table { border-collapse: collapse; margin: 8px 0 16px 0; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #f0f0f0; }
td.text, th.text { text-align: left; }
tr.failed td { background: #fde8e8; }
figure { display: inline-block; margin: 8px 16px 16px 0; }
figcaption { font-size: 13px; margin-top: 4px; }
.note { color: #666; font-size: 13px; })";

std::string mm(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", value);
  return buffer;
}

std::string frame_key(const std::string& horse, const std::string& sequence, const std::string& frame) {
  return sequence.empty() ? horse + "/prototype" : horse + "/" + sequence + "/" + frame;
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string empty_cells(int count) {
  std::string cells;
  for (int i = 0; i < count; ++i) cells += "<td></td>";
  return cells;
}

std::string cell_if(bool known, double value_mm) { return known ? "<td>" + mm(value_mm) + "</td>" : "<td></td>"; }

std::string group_cells(const GroupSummary& g) {
  std::ostringstream row;
  row << "<td>" << g.frames << "</td><td>" << g.ok_frames << "</td><td>" << g.failed_frames << "</td>";
  if (g.ok_frames == 0) return row.str() + empty_cells(18);
  row << "<td>" << mm(g.chamfer_mm) << "</td><td>" << mm(g.mesh_to_scan_mean_mm) << "</td><td>"
      << mm(g.mesh_to_scan_max_mm) << "</td><td>" << mm(g.scan_to_mesh_mean_mm) << "</td>";
  if (g.vertex_error_frames > 0) {
    row << "<td>" << mm(g.vertex_error_mean_mm) << "</td><td>" << mm(g.vertex_error_max_mm) << "</td><td>"
        << mm(g.model_vertex_error_mean_mm) << "</td>" << cell_if(g.refined_frames > 0, g.refined_vertex_error_mean_mm)
        << cell_if(g.with_data_frames > 0, g.model_with_data_mean_mm)
        << cell_if(g.with_data_frames > 0 && g.refined_frames > 0, g.refined_with_data_mean_mm);
  } else {
    row << empty_cells(6);
  }
  const bool surface = g.surface_frames > 0, refined = g.surface_refined_frames > 0;
  row << cell_if(surface, g.model_surface.to_truth_subset.mean)
      << cell_if(refined, g.refined_surface.to_truth_subset.mean)
      << cell_if(surface, g.model_surface.from_truth_subset.mean)
      << cell_if(refined, g.refined_surface.from_truth_subset.mean) << cell_if(g.drift_frames > 0, g.model_drift.median)
      << cell_if(g.drift_frames > 0, g.model_drift.p95) << cell_if(g.drift_refined_frames > 0, g.refined_drift.median)
      << cell_if(g.drift_refined_frames > 0, g.refined_drift.p95);
  return row.str();
}

const char* const kGroupHeader =
    "<th>frames</th><th>ok</th><th>failed</th><th>Chamfer (mm)</th><th>mesh-to-scan mean (mm)</th>"
    "<th>mesh-to-scan max (mm)</th><th>scan-to-mesh mean (mm)</th><th>vertex error mean (mm)</th>"
    "<th>vertex error max (mm)</th><th>model fit vertex error (mm)</th><th>refined vertex error (mm)</th>"
    "<th>model fit where the scan has data (mm)</th><th>refined where the scan has data (mm)</th>"
    "<th>model fit to true surface (mm)</th><th>refined to true surface (mm)</th>"
    "<th>true surface to model fit (mm)</th><th>true surface to refined (mm)</th>"
    "<th>model fit drift median (mm)</th><th>p95</th><th>refined drift median (mm)</th><th>p95</th>";

std::string frame_table(const std::vector<FrameEvaluation>& frames) {
  std::ostringstream out;
  out << "<table>\n<tr><th class=\"text\">frame</th><th class=\"text\">status</th><th class=\"text\">mesh</th>"
         "<th>Chamfer (mm)</th><th>mesh-to-scan mean</th><th>median</th><th>max</th><th>scan-to-mesh mean</th>"
         "<th>vertex error mean</th><th>max</th><th>model fit</th><th>refined</th><th>vertices with data</th>"
         "<th>model fit with data</th><th>refined with data</th><th>model fit to true surface</th>"
         "<th>refined to true surface</th><th>true surface to model fit</th><th>true surface to refined</th>"
         "<th>model fit drift median</th><th>refined drift median</th><th class=\"text\">flags</th>"
         "<th class=\"text\">reason</th></tr>\n";
  for (const FrameEvaluation& f : frames) {
    out << "<tr" << (f.ok ? "" : " class=\"failed\"") << "><td class=\"text\">"
        << escape_html(f.sequence.empty() ? f.horse : f.frame) << "</td><td class=\"text\">" << (f.ok ? "ok" : "failed")
        << "</td><td class=\"text\">" << escape_html(f.mesh_source) << "</td>";
    if (f.ok) {
      out << "<td>" << mm(f.surface.chamfer_mm) << "</td><td>" << mm(f.surface.mesh_to_scan.mean) << "</td><td>"
          << mm(f.surface.mesh_to_scan.median) << "</td><td>" << mm(f.surface.mesh_to_scan.max) << "</td><td>"
          << mm(f.surface.scan_to_mesh.mean) << "</td>";
    } else {
      out << empty_cells(5);
    }
    if (f.vertex_error) {
      out << "<td>" << mm(f.vertex_error->mean) << "</td><td>" << mm(f.vertex_error->max) << "</td>";
    } else {
      out << empty_cells(2);
    }
    if (const std::optional<TruthErrors>& t = f.truth_errors) {
      const bool data = t->with_data_vertices > 0;
      out << "<td>" << mm(t->model_fit.mean) << "</td>"
          << cell_if(t->refined.has_value(), t->refined ? t->refined->mean : 0.0) << "<td>" << t->with_data_vertices
          << "</td>" << cell_if(data, t->model_fit_with_data.mean)
          << cell_if(data && t->refined_with_data, t->refined_with_data ? t->refined_with_data->mean : 0.0);
    } else {
      out << empty_cells(5);
    }
    if (const std::optional<SurfaceTruthErrors>& t = f.surface_truth) {
      const std::optional<SurfaceDistance>& r = t->refined;
      out << "<td>" << mm(t->model_fit.to_truth_subset.mean) << "</td>"
          << cell_if(r.has_value(), r ? r->to_truth_subset.mean : 0.0) << "<td>"
          << mm(t->model_fit.from_truth_subset.mean) << "</td>"
          << cell_if(r.has_value(), r ? r->from_truth_subset.mean : 0.0);
    } else {
      out << empty_cells(4);
    }
    if (const std::optional<DriftErrors>& d = f.drift) {
      out << "<td>" << mm(d->model_fit.median) << "</td>"
          << cell_if(d->refined.has_value(), d->refined ? d->refined->median : 0.0);
    } else {
      out << empty_cells(2);
    }
    out << "<td class=\"text\">" << escape_html(join(f.flags, ", ")) << "</td><td class=\"text\">"
        << escape_html(f.reason) << "</td></tr>\n";
  }
  out << "</table>\n";
  return out.str();
}

std::string error_plot(const SequenceEvaluation& sequence) {
  const double gap = std::numeric_limits<double>::quiet_NaN();
  PlotSeries to_scan{"mesh-to-scan mean", "#1f77b4", {}}, chamfer{"Chamfer", "#ff7f0e", {}},
      vertex{"vertex error mean", "#2ca02c", {}}, model_fit{"model fit vertex error mean", "#9467bd", {}},
      to_truth{"to true surface mean", "#8c564b", {}}, drift{"drift median", "#e377c2", {}};
  std::vector<std::string> labels;
  PlotOptions options;
  bool any_vertex = false, any_model_fit = false, any_surface = false, any_drift = false;
  for (size_t i = 0; i < sequence.frames.size(); ++i) {
    const FrameEvaluation& f = sequence.frames[i];
    labels.push_back(f.frame);
    to_scan.values.push_back(f.ok ? f.surface.mesh_to_scan.mean : gap);
    chamfer.values.push_back(f.ok ? f.surface.chamfer_mm : gap);
    vertex.values.push_back(f.vertex_error ? f.vertex_error->mean : gap);
    model_fit.values.push_back(f.truth_errors && f.truth_errors->refined ? f.truth_errors->model_fit.mean : gap);
    any_model_fit = any_model_fit || (f.truth_errors && f.truth_errors->refined);
    any_vertex = any_vertex || f.vertex_error.has_value();
    // The measured mesh's, as the vertex error: refined.ply when present, else model.ply.
    const SurfaceDistance* measured = !f.surface_truth           ? nullptr
                                      : f.surface_truth->refined ? &*f.surface_truth->refined
                                                                 : &f.surface_truth->model_fit;
    to_truth.values.push_back(measured ? measured->to_truth_subset.mean : gap);
    const DistanceStats* drifted = !f.drift ? nullptr : f.drift->refined ? &*f.drift->refined : &f.drift->model_fit;
    drift.values.push_back(drifted ? drifted->median : gap);
    any_surface = any_surface || measured;
    any_drift = any_drift || drifted;
    if (!f.ok) options.marked.push_back(static_cast<int>(i));
  }
  std::vector<PlotSeries> series{to_scan, chamfer};
  if (any_vertex) series.push_back(vertex);
  if (any_model_fit) series.push_back(model_fit);
  if (any_surface) series.push_back(to_truth);
  if (any_drift) series.push_back(drift);
  return svg_line_plot(series, labels, options);
}

const FrameOutputs* find_frame(const BatchOutputs& outputs, const FrameEvaluation& frame) {
  for (const HorseOutputs& horse : outputs.horses) {
    if (horse.name != frame.horse) continue;
    for (const SequenceOutputs& sequence : horse.sequences) {
      if (sequence.name != frame.sequence) continue;
      for (const FrameOutputs& f : sequence.frames) {
        if (f.frame == frame.frame) return &f;
      }
    }
  }
  return nullptr;
}

// The picture of one frame and, with options.views, its 3D view (counted in `views`).
std::string figure_html(const BatchOutputs& outputs, const FrameEvaluation& frame, const std::string& role,
                        const ReportOptions& options, int index, int* views) {
  const std::string key = frame_key(frame.horse, frame.sequence, frame.frame);
  const FrameOutputs* files = find_frame(outputs, frame);
  std::ostringstream out;
  try {
    if (files == nullptr || files->mesh_path.empty() || files->measured_scan_path().empty()) {
      throw Error("its registration or scan is missing from " + outputs.root);
    }
    const model::TriangleMesh mesh = model::read_mesh(files->mesh_path);
    const model::PointCloud scan = cleaning::read_point_cloud(files->measured_scan_path(), model::Units::Metres);
    const Eigen::VectorXd distances_mm = 1e3 * nearest_scan_distances(mesh.vertices, scan.points);
    const RgbImage image = frame_figure(mesh, scan, distances_mm, options.figure);
    out << "<figure>\n<img alt=\"" << escape_html(key) << "\" width=\"" << image.width << "\" height=\"" << image.height
        << "\" src=\"data:image/png;base64," << base64_encode(encode_png(image)) << "\"/>\n<figcaption>"
        << escape_html(role) << " frame <b>" << escape_html(frame.frame) << "</b> (mesh-to-scan mean "
        << mm(frame.surface.mesh_to_scan.mean) << " mm): scan | registration (" << escape_html(files->mesh_source)
        << ") | mesh-to-scan distance over the whole mesh, clipped at " << mm(options.figure.clip_mm) << " mm<br/>\n"
        << svg_color_bar(options.figure.clip_mm, "heat-" + std::to_string(index)) << "</figcaption>\n</figure>\n";
    if (options.views) {
      FrameViewOptions view = options.view;
      view.clip_mm = options.figure.clip_mm;
      out << frame_view_html(mesh, scan, distances_mm,
                             escape_html(role) + " frame <b>" + escape_html(frame.frame) +
                                 "</b> in 3D: scan points and the registration coloured as in the heat map",
                             view);
      ++*views;
    }
  } catch (const Error& error) {
    out << "<p class=\"note\">" << escape_html(role) << " frame " << escape_html(key) << ": no picture ("
        << escape_html(error.what()) << ")</p>\n";
  }
  return out.str();
}

std::string summary_json_table(const nlohmann::json& summary) {
  std::ostringstream out;
  out << "<table>\n<tr><th class=\"text\">summary.json</th><th class=\"text\">value</th></tr>\n";
  const auto row = [&](const std::string& key, const nlohmann::json& value) {
    out << "<tr><td class=\"text\">" << escape_html(key) << "</td><td class=\"text\">"
        << escape_html(value.is_string() ? value.get<std::string>() : value.dump()) << "</td></tr>\n";
  };
  for (const auto& [key, value] : summary.items()) {
    if (value.is_object()) {
      for (const auto& [sub, sub_value] : value.items()) {
        if (!sub_value.is_structured()) row(key + "." + sub, sub_value);
      }
    } else if (value.is_array()) {
      row(key, nlohmann::json(std::to_string(value.size()) + " entries"));
    } else {
      row(key, value);
    }
  }
  out << "</table>\n";
  return out.str();
}

}  // namespace

std::string report_html(const BatchOutputs& outputs, const EvaluationResult& evaluation, const ReportOptions& options) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>"
       << escape_html(options.title) << "</title>\n<style>\n"
       << kStyle << "\n"
       << frame_view_style() << "\n</style>\n</head>\n<body>\n<h1>" << escape_html(options.title) << "</h1>\n"
       << "<p>Outputs: <code>" << escape_html(outputs.root) << "</code>"
       << (evaluation.ground_truth_dir.empty()
               ? std::string()
               : "; ground truth: <code>" + escape_html(evaluation.ground_truth_dir) + "</code>")
       << "</p>\n";

  html << "<h2>Run summary</h2>\n<table>\n<tr><th class=\"text\">group</th>" << kGroupHeader << "</tr>\n"
       << "<tr><td class=\"text\">sequence frames</td>" << group_cells(evaluation.run) << "</tr>\n"
       << "<tr><td class=\"text\">prototypes</td>" << group_cells(evaluation.prototype_summary) << "</tr>\n</table>\n";
  if (outputs.summary.is_object()) html << summary_json_table(outputs.summary);
  html << "<p class=\"note\">Distances in mm over the evaluation subset (" << evaluation.subset_vertices
       << " vertices; left out: " << escape_html(join(evaluation.excluded_parts, ", "))
       << "). Mesh-to-scan: subset vertex to nearest scan point. Scan-to-mesh: scan point to the registration's "
          "surface, for points closest to subset triangles. Chamfer: (mean scan-to-mesh + mean mesh-to-scan) / 2. "
          "Vertex error: distance to the ground-truth vertex. The measured mesh is refined.ply when present, else "
          "model.ply (column \"mesh\"); the model fit (model.ply) and the refined mesh are also shown side by side, "
          "over "
          "the subset and over its vertices where the scan has data (a scan point within "
       << mm(evaluation.coverage_radius_mm)
       << " mm of the measured mesh's vertex). Surface distances need no vertex correspondence (a true mesh of any "
          "topology): subset vertices to the true surface, and area-uniform samples of the true surface to the "
          "registration's, for samples closest to subset triangles. Drift: a subset vertex located on the true surface "
          "at the sequence's first measured frame, carried by the true mesh's own triangles, against where the "
          "registration put it. Group values are means of per-frame means (medians, p95s) and maxima of per-frame "
          "maxima.</p>\n";

  html << "<h2>Sequences</h2>\n<table>\n<tr><th class=\"text\">horse</th><th class=\"text\">sequence</th>"
       << kGroupHeader << "<th class=\"text\">worst frame</th><th class=\"text\">median frame</th></tr>\n";
  for (const SequenceEvaluation& sequence : evaluation.sequences) {
    html << "<tr><td class=\"text\">" << escape_html(sequence.horse) << "</td><td class=\"text\"><a href=\"#"
         << escape_html(sequence.horse + "-" + sequence.sequence) << "\">" << escape_html(sequence.sequence)
         << "</a></td>" << group_cells(sequence.summary) << "<td class=\"text\">"
         << escape_html(sequence.summary.worst_frame) << "</td><td class=\"text\">"
         << escape_html(sequence.summary.median_frame) << "</td></tr>\n";
  }
  html << "</table>\n";

  if (!evaluation.prototypes.empty()) html << "<h2>Prototypes</h2>\n" << frame_table(evaluation.prototypes);

  int figure_index = 0, views = 0;
  for (const SequenceEvaluation& sequence : evaluation.sequences) {
    html << "<h2 id=\"" << escape_html(sequence.horse + "-" + sequence.sequence) << "\">" << escape_html(sequence.horse)
         << " / " << escape_html(sequence.sequence) << "</h2>\n"
         << error_plot(sequence) << frame_table(sequence.frames);
    const GroupSummary& s = sequence.summary;
    for (const FrameEvaluation& frame : sequence.frames) {
      if (frame.frame == s.worst_frame) {
        html << figure_html(outputs, frame, s.worst_frame == s.median_frame ? "Worst and median" : "Worst", options,
                            figure_index++, &views);
      }
    }
    for (const FrameEvaluation& frame : sequence.frames) {
      if (frame.frame == s.median_frame && s.median_frame != s.worst_frame) {
        html << figure_html(outputs, frame, "Median", options, figure_index++, &views);
      }
    }
  }

  const std::filesystem::path learning = std::filesystem::path(outputs.root) / "learn-evaluation.json";
  if (std::filesystem::is_regular_file(learning))
    html << learning_tables_html(model::read_json_file(learning.string()), learning.string());

  html << "<h2>Failures and flags</h2>\n<ul>\n";
  int listed = 0;
  const auto list = [&](const FrameEvaluation& f) {
    const std::string key = frame_key(f.horse, f.sequence, f.frame);
    if (!f.ok) {
      html << "<li class=\"failed\"><b>" << escape_html(key) << "</b> failed: " << escape_html(f.reason) << "</li>\n";
      ++listed;
    }
    if (!f.flags.empty()) {
      html << "<li><b>" << escape_html(key) << "</b> flags: " << escape_html(join(f.flags, ", ")) << "</li>\n";
      ++listed;
    }
  };
  for (const FrameEvaluation& f : evaluation.prototypes) list(f);
  for (const SequenceEvaluation& sequence : evaluation.sequences) {
    for (const FrameEvaluation& f : sequence.frames) list(f);
  }
  if (listed == 0) html << "<li>none</li>\n";
  html << "</ul>\n";
  if (!evaluation.notes.empty()) {
    html << "<h2>Notes</h2>\n<ul>\n";
    for (const std::string& note : evaluation.notes) html << "<li>" << escape_html(note) << "</li>\n";
    html << "</ul>\n";
  }
  if (views > 0) html << frame_view_scripts();
  html << "</body>\n</html>\n";
  return html.str();
}

}  // namespace varen::tools
