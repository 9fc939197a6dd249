#include "varen/learning/deformer_evaluation.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/params_io.h"
#include "varen/model/parallel_for.h"
#include "varen/model/personal_shape.h"
#include "varen/registration/correspondences.h"
#include "varen/tools/evaluation/accuracy.h"
#include "varen/tools/evaluation/ground_truth.h"

namespace varen::learning {
namespace {

void check_row(const DeformerRow& row, const model::BodyModel& run_model) {
  if (row.model.num_vertices() != run_model.num_vertices())
    throw file_error(row.source, std::to_string(row.model.num_vertices()) + " vertices, the run's model '" +
                                     run_model.name + "' has " + std::to_string(run_model.num_vertices()));
  if (row.model.parents != run_model.parents || row.model.num_betas() != run_model.num_betas())
    throw file_error(row.source, "its joints or betas are not those of the run's model '" + run_model.name +
                                     "': the run's params do not pose it");
}

// RMS over the vertices of each offset's component along its vertex's unit normal (mm).
double normal_rms_mm(const Eigen::MatrixX3d& offsets, const Eigen::MatrixX3d& normals) {
  return 1e3 * std::sqrt(offsets.cwiseProduct(normals).rowwise().sum().squaredNorm() / offsets.rows());
}

// Vertex normals of the rest pose the offsets are expressed in: the personal model at the frame's
// betas, unposed.
Eigen::MatrixX3d rest_surface_normals(const model::BodyModel& model, const model::Params& params,
                                      const Eigen::MatrixX3d& personal_shape) {
  model::Params rest = params;
  rest.global_orient.setZero();
  rest.body_pose.setZero();
  rest.transl.setZero();
  model::EvaluateOptions options;
  options.correctives = model::PoseCorrectives::None;
  const Eigen::MatrixX3d vertices =
      model::evaluate(model::with_personal_shape(model, personal_shape), rest, options).vertices;
  return registration::vertex_normals(vertices, model.faces);
}

// One horse's sums over its held-out frames that centre the offset differences on their mean:
// sum_t |d_t|^2 (over the vertices) and sum_t d_t, per row and then the reference's own offsets.
struct WithinHorseSums {
  FrameRole role = FrameRole::HeldOutFrame;
  int frames = 0;
  std::vector<double> squared;
  std::vector<Eigen::MatrixX3d> sums;
};

void add_to_sums(WithinHorseSums& sums, size_t slot, const Eigen::MatrixX3d& difference) {
  sums.squared[slot] += difference.squaredNorm();
  sums.sums[slot] += difference;
}

// The centred RMS (mm) of every slot over the horses of `role`: sqrt(sum_h (sum_t |d_t|^2 -
// |sum_t d_t|^2 / T_h) / (frames x V)); empty when the role has no frame.
std::vector<double> within_horse_rms_mm(const std::map<std::string, WithinHorseSums>& horses, FrameRole role,
                                        size_t slots, Eigen::Index vertices) {
  std::vector<double> total(slots, 0.0);
  int frames = 0;
  for (const auto& [horse, sums] : horses) {
    if (sums.role != role) continue;
    frames += sums.frames;
    for (size_t k = 0; k < slots; ++k) total[k] += sums.squared[k] - sums.sums[k].squaredNorm() / sums.frames;
  }
  if (frames == 0) return {};
  for (double& value : total) value = 1e3 * std::sqrt(std::max(0.0, value) / (static_cast<double>(frames) * vertices));
  return total;
}

DeformerTable summarize_table(const std::string& name, const DeformerEvaluationResult& result, FrameRole role) {
  DeformerTable table;
  table.name = name;
  const size_t rows = result.rows.size();
  std::vector<std::vector<double>> chamfer(rows), mesh_to_scan(rows), offsets(rows), normal_offsets(rows),
      to_truth(rows), from_truth(rows);
  std::vector<double> reference, normal_reference;
  for (const FrameDeformerErrors& frame : result.frames) {
    if (frame.role != role) continue;
    ++table.frames;
    for (size_t r = 0; r < rows; ++r) {
      chamfer[r].push_back(frame.chamfer_mm[r]);
      mesh_to_scan[r].push_back(frame.mesh_to_scan_mm[r]);
      if (!frame.offset_error_rms_mm.empty()) {
        offsets[r].push_back(frame.offset_error_rms_mm[r]);
        normal_offsets[r].push_back(frame.normal_offset_error_rms_mm[r]);
      }
      if (!frame.to_truth_mm.empty()) {
        to_truth[r].push_back(frame.to_truth_mm[r]);
        from_truth[r].push_back(frame.from_truth_mm[r]);
      }
    }
    if (!frame.offset_error_rms_mm.empty()) {
      reference.push_back(frame.reference_offsets_rms_mm);
      normal_reference.push_back(frame.reference_normal_offsets_rms_mm);
    }
  }
  table.reference_offsets_rms_mm = summarize_sample(reference);
  table.reference_normal_offsets_rms_mm = summarize_sample(normal_reference);
  int a = -1, b = -1;
  for (size_t r = 0; r < rows; ++r) {
    table.rows.push_back({result.rows[r], summarize_sample(chamfer[r]), summarize_sample(mesh_to_scan[r]),
                          summarize_sample(offsets[r]), summarize_sample(normal_offsets[r]),
                          summarize_sample(to_truth[r]), summarize_sample(from_truth[r]), std::nullopt});
    if (result.rows[r] == result.compared_a) a = static_cast<int>(r);
    if (result.rows[r] == result.compared_b) b = static_cast<int>(r);
  }
  if (a >= 0 && b >= 0 && table.frames > 0) {
    table.chamfer_test = wilcoxon_signed_rank(chamfer[a], chamfer[b]);
    table.mesh_to_scan_test = wilcoxon_signed_rank(mesh_to_scan[a], mesh_to_scan[b]);
  }
  return table;
}

nlohmann::json test_json(const WilcoxonTest& test) {
  return {{"pairs", test.pairs}, {"w_plus", test.w_plus}, {"z", test.z}, {"p_value", test.p_value}};
}

// Per-row values, or null for a measure that was not taken.
nlohmann::json values_or_null(const std::vector<double>& values) {
  return values.empty() ? nlohmann::json(nullptr) : nlohmann::json(values);
}

nlohmann::json summary_json(const SampleSummary& summary) {
  if (summary.count == 0) return nullptr;
  return {{"mean", summary.mean}, {"std", summary.std}};
}

nlohmann::json optional_json(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json table_json(const DeformerTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (const RowSummary& row : table.rows) {
    rows.push_back({{"name", row.name},
                    {"chamfer_mm", {{"mean", row.chamfer_mm.mean}, {"std", row.chamfer_mm.std}}},
                    {"mesh_to_scan_mm", {{"mean", row.mesh_to_scan_mm.mean}, {"std", row.mesh_to_scan_mm.std}}},
                    {"offset_error_rms_mm", summary_json(row.offset_error_rms_mm)},
                    {"normal_offset_error_rms_mm", summary_json(row.normal_offset_error_rms_mm)},
                    {"within_horse_offset_error_rms_mm", optional_json(row.within_horse_offset_error_rms_mm)},
                    {"to_truth_mm", summary_json(row.to_truth_mm)},
                    {"from_truth_mm", summary_json(row.from_truth_mm)}});
  }
  nlohmann::json wilcoxon = nullptr;
  if (table.chamfer_test)
    wilcoxon = {{"chamfer", test_json(*table.chamfer_test)}, {"mesh_to_scan", test_json(*table.mesh_to_scan_test)}};
  return {{"frames", table.frames},
          {"rows", rows},
          {"reference_offsets_rms_mm", summary_json(table.reference_offsets_rms_mm)},
          {"reference_normal_offsets_rms_mm", summary_json(table.reference_normal_offsets_rms_mm)},
          {"reference_within_horse_offsets_rms_mm", optional_json(table.reference_within_horse_offsets_rms_mm)},
          {"wilcoxon", wilcoxon}};
}

void table_markdown(std::ostringstream& out, const std::string& title, const DeformerTable& table,
                    const DeformerEvaluationResult& result) {
  out << "### " << title << " (" << table.frames << " frames)\n\n";
  if (table.frames == 0) {
    out << "No held-out frame.\n\n";
    return;
  }
  const bool reference = table.reference_offsets_rms_mm.count > 0;
  const bool truth = !table.rows.empty() && table.rows.front().to_truth_mm.count > 0;
  out << "| model | Chamfer mean (mm) | Chamfer std | mesh-to-scan mean (mm) | mesh-to-scan std |"
      << (truth ? " to true surface mean (mm) | std | true surface to model mean (mm) | std |" : "")
      << (reference ? " offsets vs reference RMS (mm) | along the normals (mm) | within each horse (mm) |" : "")
      << "\n";
  out << "|---|---|---|---|---|" << (truth ? "---|---|---|---|" : "") << (reference ? "---|---|---|" : "") << "\n";
  char line[512];
  for (const RowSummary& row : table.rows) {
    std::snprintf(line, sizeof(line), "| %s | %.2f | %.2f | %.2f | %.2f |", row.name.c_str(), row.chamfer_mm.mean,
                  row.chamfer_mm.std, row.mesh_to_scan_mm.mean, row.mesh_to_scan_mm.std);
    out << line;
    if (truth) {
      std::snprintf(line, sizeof(line), " %.2f | %.2f | %.2f | %.2f |", row.to_truth_mm.mean, row.to_truth_mm.std,
                    row.from_truth_mm.mean, row.from_truth_mm.std);
      out << line;
    }
    if (reference) {
      std::snprintf(line, sizeof(line), " %.2f | %.2f | %.2f |", row.offset_error_rms_mm.mean,
                    row.normal_offset_error_rms_mm.mean, row.within_horse_offset_error_rms_mm.value_or(NAN));
      out << line;
    }
    out << "\n";
  }
  out << "\n";
  if (reference) {
    std::snprintf(line, sizeof(line),
                  "The reference deformer's own rest-pose offsets: RMS %.2f mm, %.2f mm along the normals (mean "
                  "over the frames), %.2f mm centred on each horse's mean; a row's offsets vs reference is the RMS "
                  "of its offsets minus the reference's, whole, along the rest surface's normals, and with both "
                  "centred on their mean over each horse's frames (what the pose changes within a horse).\n\n",
                  table.reference_offsets_rms_mm.mean, table.reference_normal_offsets_rms_mm.mean,
                  table.reference_within_horse_offsets_rms_mm.value_or(NAN));
    out << line;
  }
  if (table.chamfer_test) {
    std::snprintf(line, sizeof(line),
                  "Wilcoxon signed-rank test, %s against %s (normal approximation, tie-corrected): p = %.3g "
                  "(Chamfer), %.3g (mesh-to-scan).\n\n",
                  result.compared_a.c_str(), result.compared_b.c_str(), table.chamfer_test->p_value,
                  table.mesh_to_scan_test->p_value);
    out << line;
  }
}

}  // namespace

PosedRows pose_rows(const TrackedFrame& frame, const model::BodyModel& run_model, const std::vector<DeformerRow>& rows,
                    const Eigen::MatrixX3d& personal_shape) {
  PosedRows posed;
  posed.params = model::read_params(frame.dir + "/params.json", run_model);
  posed.scan = cleaning::read_point_cloud(frame.scan_path, model::Units::Metres);
  for (const DeformerRow& row : rows) {
    model::EvaluateOptions evaluate;
    evaluate.correctives = row.correctives;
    model::TriangleMesh mesh;
    mesh.vertices =
        model::evaluate(model::with_personal_shape(row.model, personal_shape), posed.params, evaluate).vertices;
    mesh.faces = row.model.faces;
    posed.meshes.push_back(std::move(mesh));
  }
  return posed;
}

DeformerEvaluationResult evaluate_deformers(const tools::BatchOutputs& outputs, const model::BodyModel& run_model,
                                            const std::vector<DeformerRow>& rows,
                                            const tools::EvaluationConfig& subset_config,
                                            const DeformerEvaluationOptions& options) {
  for (const DeformerRow& row : rows) check_row(row, run_model);
  if (options.reference) check_row({"reference", "reference model", *options.reference, {}}, run_model);
  std::vector<TrackedFrame> held_out;
  for (TrackedFrame& frame : list_tracked_frames(outputs, options.holdout))
    if (frame.role != FrameRole::Training) held_out.push_back(std::move(frame));
  if (held_out.empty())
    throw file_error(outputs.root, "no held-out frame to evaluate (give the holdout the deformers were learned with)");
  const bool truth = !options.ground_truth_dir.empty();
  std::vector<std::string> truth_paths(held_out.size());
  if (truth) {
    if (!std::filesystem::is_directory(options.ground_truth_dir))
      throw file_error(options.ground_truth_dir, "no such ground-truth folder");
    for (size_t f = 0; f < held_out.size(); ++f) {
      const TrackedFrame& frame = held_out[f];
      truth_paths[f] = tools::find_ground_truth(options.ground_truth_dir, frame.horse, frame.sequence, frame.frame);
      if (truth_paths[f].empty())
        throw file_error(
            tools::expected_ground_truth_mesh(options.ground_truth_dir, frame.horse, frame.sequence, frame.frame),
            "no ground truth for held-out frame " + frame.horse + "/" + frame.sequence + "/" + frame.frame +
                " (nor a .params.json)");
    }
  }
  const model::BodyModel& truth_model = options.reference ? *options.reference : run_model;

  const std::vector<int> subset = tools::evaluation_vertices(run_model, subset_config);
  std::map<std::string, Eigen::MatrixX3d> personal_shapes;
  for (const TrackedFrame& frame : held_out)
    if (!personal_shapes.count(frame.horse))
      personal_shapes[frame.horse] = read_horse_personal_shape(outputs, frame.horse, run_model);

  DeformerEvaluationResult result;
  result.compared_a = options.compared_a;
  result.compared_b = options.compared_b;
  result.subset_vertices = static_cast<int>(subset.size());
  for (const DeformerRow& row : rows) result.rows.push_back(row.name);
  result.frames.resize(held_out.size());
  std::map<std::string, WithinHorseSums> within_horse;
  std::mutex within_horse_mutex;
  if (options.reference) {
    for (const TrackedFrame& frame : held_out) {
      WithinHorseSums& sums = within_horse[frame.horse];
      if (sums.frames++ > 0) continue;
      sums.role = frame.role;
      sums.squared.assign(rows.size() + 1, 0.0);
      sums.sums.assign(rows.size() + 1, Eigen::MatrixX3d::Zero(run_model.num_vertices(), 3));
    }
  }
  model::parallel_for_each_index(static_cast<int>(held_out.size()), options.threads, [&](int index) {
    const TrackedFrame& frame = held_out[index];
    FrameDeformerErrors& errors = result.frames[index];
    errors.horse = frame.horse;
    errors.sequence = frame.sequence;
    errors.frame = frame.frame;
    errors.role = frame.role;
    const Eigen::MatrixX3d& shape = personal_shapes.at(frame.horse);
    const PosedRows posed = pose_rows(frame, run_model, rows, shape);
    const model::Params& params = posed.params;
    model::TriangleMesh true_mesh;
    Eigen::MatrixX3d true_samples;
    if (truth) {
      errors.ground_truth = truth_paths[index];
      true_mesh = tools::ground_truth_mesh(truth_paths[index], truth_model);
      true_samples = tools::surface_samples(true_mesh, options.surface);
    }
    Eigen::MatrixX3d reference_offsets, rest_normals;
    if (options.reference) {
      reference_offsets = model_rest_offsets(*options.reference, params, shape);
      errors.reference_offsets_rms_mm = offsets_rms_mm(reference_offsets);
      rest_normals = rest_surface_normals(run_model, params, shape);
      errors.reference_normal_offsets_rms_mm = normal_rms_mm(reference_offsets, rest_normals);
    }
    std::vector<Eigen::MatrixX3d> differences;
    for (size_t r = 0; r < rows.size(); ++r) {
      const DeformerRow& row = rows[r];
      const model::TriangleMesh& mesh = posed.meshes[r];
      const tools::SurfaceErrors measured = tools::surface_errors(mesh, posed.scan, subset);
      errors.chamfer_mm.push_back(measured.chamfer_mm);
      errors.mesh_to_scan_mm.push_back(measured.mesh_to_scan.mean);
      if (truth) {
        const tools::SurfaceDistance distance = tools::surface_distance(mesh, true_mesh, true_samples, subset);
        errors.to_truth_mm.push_back(distance.to_truth_subset.mean);
        errors.from_truth_mm.push_back(distance.from_truth_subset.mean);
      }
      if (options.reference) {
        const Eigen::MatrixX3d difference =
            model_rest_offsets(row.model, params, shape, row.correctives) - reference_offsets;
        errors.offset_error_rms_mm.push_back(offsets_rms_mm(difference));
        errors.normal_offset_error_rms_mm.push_back(normal_rms_mm(difference, rest_normals));
        differences.push_back(difference);
      }
    }
    if (options.reference) {
      const std::lock_guard<std::mutex> lock(within_horse_mutex);
      WithinHorseSums& sums = within_horse.at(frame.horse);
      for (size_t r = 0; r < rows.size(); ++r) add_to_sums(sums, r, differences[r]);
      add_to_sums(sums, rows.size(), reference_offsets);
    }
  });
  result.in_shape = summarize_table("in_shape", result, FrameRole::HeldOutFrame);
  result.out_shape = summarize_table("out_shape", result, FrameRole::HeldOutHorse);
  for (DeformerTable* table : {&result.in_shape, &result.out_shape}) {
    const std::vector<double> centred =
        within_horse_rms_mm(within_horse, table == &result.in_shape ? FrameRole::HeldOutFrame : FrameRole::HeldOutHorse,
                            rows.size() + 1, run_model.num_vertices());
    if (centred.empty()) continue;
    for (size_t r = 0; r < rows.size(); ++r) table->rows[r].within_horse_offset_error_rms_mm = centred[r];
    table->reference_within_horse_offsets_rms_mm = centred.back();
  }
  return result;
}

std::string deformer_evaluation_markdown(const DeformerEvaluationResult& result) {
  std::ostringstream out;
  out << "Errors in mm over the evaluation vertex subset (" << result.subset_vertices
      << " vertices) of the held-out frames: Chamfer is the symmetric mean of scan-to-mesh and mesh-to-scan.";
  if (!result.frames.empty() && !result.frames.front().to_truth_mm.empty())
    out << " Against the ground truth: the model's vertices to the true surface and the true surface's samples to "
           "the model, point to triangle, neither bounded by the scan's point spacing and noise.";
  out << "\n\n";
  table_markdown(out, "In-shape (horses trained on, frames held out)", result.in_shape, result);
  table_markdown(out, "Out-shape (horses held out)", result.out_shape, result);
  return out.str();
}

nlohmann::json deformer_evaluation_json(const DeformerEvaluationResult& result) {
  nlohmann::json frames = nlohmann::json::array();
  const nlohmann::json null = nullptr;
  for (const FrameDeformerErrors& frame : result.frames) {
    const bool with_reference = !frame.offset_error_rms_mm.empty();
    frames.push_back(
        {{"horse", frame.horse},
         {"sequence", frame.sequence},
         {"frame", frame.frame},
         {"set", frame.role == FrameRole::HeldOutHorse ? "out_shape" : "in_shape"},
         {"chamfer_mm", frame.chamfer_mm},
         {"mesh_to_scan_mm", frame.mesh_to_scan_mm},
         {"offset_error_rms_mm", values_or_null(frame.offset_error_rms_mm)},
         {"reference_offsets_rms_mm", with_reference ? nlohmann::json(frame.reference_offsets_rms_mm) : null},
         {"normal_offset_error_rms_mm", values_or_null(frame.normal_offset_error_rms_mm)},
         {"reference_normal_offsets_rms_mm",
          with_reference ? nlohmann::json(frame.reference_normal_offsets_rms_mm) : null},
         {"to_truth_mm", values_or_null(frame.to_truth_mm)},
         {"from_truth_mm", values_or_null(frame.from_truth_mm)},
         {"ground_truth", frame.ground_truth.empty() ? null : nlohmann::json(frame.ground_truth)}});
  }
  return {{"rows", result.rows},
          {"subset_vertices", result.subset_vertices},
          {"compared", {result.compared_a, result.compared_b}},
          {"in_shape", table_json(result.in_shape)},
          {"out_shape", table_json(result.out_shape)},
          {"frames", frames}};
}

}  // namespace varen::learning
