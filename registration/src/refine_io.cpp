#include "varen/registration/refine_io.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/ndarray.h"
#include "varen/model/io/npy.h"
#include "varen/registration/fit_io.h"

namespace varen::registration {
namespace {

nlohmann::json distances_json(const FitMetrics& metrics) {
  return {{"scan_to_mesh_mm", distance_stats_json(metrics.scan_to_mesh)}, {"mesh_to_scan_mm", distance_stats_json(metrics.mesh_to_scan)}};
}

}  // namespace

nlohmann::json refine_metrics_json(const RefineResult& result, const FrameQuality* quality) {
  nlohmann::json out = distances_json(result.metrics);
  out["mesh_to_scan_data_mm"] = distance_stats_json(result.mesh_to_scan_data);
  out["model_fit"] = distances_json(result.model_metrics);
  out["displacement_mm"] = distance_stats_json(displacement_stats_mm(result.displacement));
  out["vertices_with_data"] = result.has_data.sum();
  out["flipped_faces"] = result.check.flipped_faces;
  out["new_self_intersections"] = result.check.new_self_intersections;
  out["intersections_reverted"] = result.intersections_reverted;
  out["reverted_vertices"] = result.reverted_vertices;
  out["extended_vertices"] = result.extended_vertices;
  out["iterations"] = result.iterations;
  out["coarse_stages"] = result.coarse_stages_run;
  out["seconds"] = result.seconds;
  if (quality != nullptr) out["quality"] = frame_quality_json(*quality);
  return out;
}

std::vector<std::string> refine_output_paths(const std::string& dir, const std::string& stem) {
  const std::string base = (std::filesystem::path(dir) / stem).string();
  return {base + ".ply", base + ".displacement.npy", base + ".metrics.json"};
}

void write_refine_outputs(const std::string& dir, const std::string& stem, const Eigen::MatrixX3i& faces,
                          const RefineResult& result, const FrameQuality* quality) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw file_error(dir, "cannot create the output folder: " + error.message());
  const std::vector<std::string> paths = refine_output_paths(dir, stem);
  model::TriangleMesh mesh;
  mesh.vertices = result.vertices;
  mesh.faces = faces;
  mesh.vertex_properties["displacement_mm"] = 1e3 * result.displacement.rowwise().norm();
  model::write_mesh_ply(paths[0], mesh);
  write_file_atomically(paths[1], serialize_npy(NdArray::from_matrix(result.displacement, DType::Float32)));
  write_file_atomically(paths[2], refine_metrics_json(result, quality).dump(2) + "\n");
}

}  // namespace varen::registration
