#include "varen/tools/simulator/capture_writer.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/npy.h"

namespace varen::tools {
namespace {

void make_parent_directory(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code error;
  std::filesystem::create_directories(parent, error);
  if (error) throw file_error(parent.string(), "cannot create directory: " + error.message());
}

}  // namespace

CaptureFramePaths capture_frame_paths(const std::string& scan_dir, const std::string& truth_dir,
                                      const std::string& stem) {
  const std::filesystem::path scans(scan_dir), truth(truth_dir);
  return {(scans / (stem + ".ply")).string(), (truth / (stem + ".labels.npy")).string(),
          (truth / (stem + ".horse_faces.npy")).string(), (truth / (stem + ".mesh.ply")).string(),
          (truth / (stem + ".capture.json")).string()};
}

void write_point_labels(const std::string& path, const ScanCapture& scan) {
  std::vector<std::int64_t> labels(scan.labels.data(), scan.labels.data() + scan.labels.size());
  make_parent_directory(path);
  write_file_atomically(path, serialize_npy(NdArray::from_ints(labels, {scan.size()}, DType::UInt8)));
}

void write_capture_frame(const CaptureFramePaths& paths, const ScanCapture& scan, const model::TriangleMesh& horse,
                         const CaptureLayout& layout, model::Units units, const nlohmann::json& extra) {
  if (units == model::Units::Auto) throw Error("capture: output units must be m or mm, not auto");
  for (const std::string* path : {&paths.scan, &paths.labels, &paths.horse_faces, &paths.mesh, &paths.capture}) {
    make_parent_directory(*path);
  }
  write_point_labels(paths.labels, scan);
  std::vector<std::int64_t> faces(scan.horse_faces.data(), scan.horse_faces.data() + scan.horse_faces.size());
  write_file_atomically(paths.horse_faces, serialize_npy(NdArray::from_ints(faces, {scan.size()}, DType::Int32)));
  model::TriangleMesh truth;
  truth.vertices = horse.vertices;
  truth.faces = horse.faces;
  model::write_mesh_ply(paths.mesh, truth);

  nlohmann::json json = layout_to_json(layout);
  nlohmann::json counts = nlohmann::json::object();
  for (int label = 0; label < kNumPointLabels; ++label) {
    counts[point_label_name(static_cast<PointLabel>(label))] = (scan.labels.array() == label).count();
  }
  json["scan"] = {{"file", std::filesystem::path(paths.scan).filename().string()},
                  {"units", model::units_name(units)},
                  {"points", scan.size()},
                  {"rays", scan.rays},
                  {"dropped_grazing", scan.dropped_grazing},
                  {"dropped_holes_and_removed_parts", scan.dropped_holes},
                  {"label_counts", counts}};
  if (extra.is_object()) json.update(extra);
  write_file_atomically(paths.capture, json.dump(2) + "\n");

  model::TriangleMesh points;
  points.vertices = scan.points;
  points.faces.resize(0, 3);
  model::write_mesh_ply(paths.scan, points, true, units);
}

}  // namespace varen::tools
