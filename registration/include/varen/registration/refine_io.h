#pragma once
// Writing the outputs of a refinement into a folder:
//   <dir>/<stem>.ply                the refined full-resolution mesh, with the float vertex property
//                                   "displacement_mm" (|refined - model fit| per vertex, millimetres)
//   <dir>/<stem>.displacement.npy   float32 (V, 3): refined - model fit per vertex (metres)
//   <dir>/<stem>.metrics.json       { "scan_to_mesh_mm": {mean, median, p95, max, count}, "mesh_to_scan_mm": {...},
//                                     "mesh_to_scan_data_mm": {...}   (vertices with data only),
//                                     "model_fit": {"scan_to_mesh_mm", "mesh_to_scan_mm"},
//                                     "displacement_mm": {...}, "vertices_with_data": n,
//                                     "flipped_faces": n, "new_self_intersections": n,
//                                     "intersections_reverted": n, "reverted_vertices": n,
//                                     "iterations": n, "seconds": s,
//                                     "quality": frame_quality_json(...) }   (when given)
// Each file is written atomically; the folder is created when missing.

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

#include "varen/registration/frame_quality.h"
#include "varen/registration/refine.h"

namespace varen::registration {

nlohmann::json refine_metrics_json(const RefineResult& result, const FrameQuality* quality = nullptr);

// The files write_refine_outputs(dir, stem, ...) writes, in this order: mesh, displacement,
// metrics. Lets a command check them against its inputs before it refines.
std::vector<std::string> refine_output_paths(const std::string& dir, const std::string& stem);

// `faces` F x 3 of the refined mesh. Throws varen::Error naming the file that could not be written.
void write_refine_outputs(const std::string& dir, const std::string& stem, const Eigen::MatrixX3i& faces,
                          const RefineResult& result, const FrameQuality* quality = nullptr);

}  // namespace varen::registration
