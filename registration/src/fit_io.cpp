#include "varen/registration/fit_io.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/params_io.h"

namespace varen::registration {
nlohmann::json distance_stats_json(const DistanceStats& s) {
  return {{"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}, {"count", s.count}};
}

nlohmann::json fit_metrics_json(const FitResult& result) {
  nlohmann::json stages = nlohmann::json::array();
  for (const StageReport& s : result.stages)
    stages.push_back({{"name", s.name},
                      {"initial_cost", s.initial_cost},
                      {"final_cost", s.final_cost},
                      {"iterations", s.iterations},
                      {"updates", s.updates},
                      {"seconds", s.seconds}});
  nlohmann::json out = {{"scan_to_mesh_mm", distance_stats_json(result.metrics.scan_to_mesh)},
                        {"mesh_to_scan_mm", distance_stats_json(result.metrics.mesh_to_scan)},
                        {"stages", stages},
                        {"seconds", result.seconds}};
  if (!result.metrics.landmark_distance_mm.empty()) out["landmark_distance_mm"] = result.metrics.landmark_distance_mm;
  if (!result.restarted_limbs.empty())
    out["limb_restarts"] = {{"limbs", result.restarted_limbs}, {"kept", result.restart_kept}};
  return out;
}

std::vector<std::string> fit_output_paths(const std::string& dir, const std::string& stem) {
  const std::string base = (std::filesystem::path(dir) / stem).string();
  return {base + ".params.json", base + ".ply", base + ".metrics.json"};
}

void write_fit_outputs(const std::string& dir, const std::string& stem, const model::BodyModel& model,
                       const FitResult& result, model::PoseCorrectives correctives) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw file_error(dir, "cannot create the output folder: " + error.message());
  const std::vector<std::string> paths = fit_output_paths(dir, stem);
  model::write_params(paths[0], result.params, model);
  model::EvaluateOptions options;
  options.correctives = correctives;
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, result.params, options).vertices;
  mesh.faces = model.faces;
  model::write_mesh_ply(paths[1], mesh);
  write_file_atomically(paths[2], fit_metrics_json(result).dump(2) + "\n");
}

}  // namespace varen::registration
