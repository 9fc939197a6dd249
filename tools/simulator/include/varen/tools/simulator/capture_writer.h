#pragma once
// Writing one simulated frame: the scan where the pipeline reads it, the ground truth apart from
// it (docs/FORMATS.md, "Meshes and scans"):
//   <scan_dir>/<stem>.ply                      scan points (binary PLY, in `units`)
//   <truth_dir>/<stem>.labels.npy              uint8 (N,): PointLabel of scan point i
//   <truth_dir>/<stem>.horse_faces.npy         int32 (N,): ground-truth mesh face the point came from, -1 if none
//   <truth_dir>/<stem>.mesh.ply                the ground-truth horse mesh (metres)
//   <truth_dir>/<stem>.capture.json            pods, floor, handler, holes, label counts, units
// Every file is written atomically, the scan last, so a scan never exists without its truth.

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "varen/model/io/units.h"
#include "varen/model/mesh.h"
#include "varen/tools/simulator/capture_layout.h"
#include "varen/tools/simulator/scan_capture.h"

namespace varen::tools {

struct CaptureFramePaths {
  std::string scan;
  std::string labels;
  std::string horse_faces;
  std::string mesh;
  std::string capture;
};

CaptureFramePaths capture_frame_paths(const std::string& scan_dir, const std::string& truth_dir,
                                      const std::string& stem);

// Writes the files of one frame (directories are created). `units` is Metres or Millimetres.
// `extra` (an object, may be null) is merged into the capture JSON. Throws varen::Error on I/O
// failure or Units::Auto.
void write_capture_frame(const CaptureFramePaths& paths, const ScanCapture& scan, const model::TriangleMesh& horse,
                         const CaptureLayout& layout, model::Units units, const nlohmann::json& extra);

// The per-point label file alone (uint8 .npy of shape (N,)).
void write_point_labels(const std::string& path, const ScanCapture& scan);

}  // namespace varen::tools
