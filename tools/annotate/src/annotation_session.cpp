#include "varen/tools/annotate/annotation_session.h"

#include <cstdint>
#include <filesystem>
#include <sstream>

#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/mesh_io.h"
#include "varen/tools/webview/typed_arrays.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A little-endian uint32, as typed_arrays.h writes its arrays.
std::string uint32_bytes(std::uint32_t value) {
  std::string out(4, '\0');
  for (int b = 0; b < 4; ++b) out[static_cast<size_t>(b)] = static_cast<char>((value >> (8 * b)) & 0xffu);
  return out;
}

registration::LandmarkUnits landmark_units(double metres_per_unit) {
  return metres_per_unit < 1.0 ? registration::LandmarkUnits::Millimetres : registration::LandmarkUnits::Metres;
}

std::string point_text(const Eigen::Vector3d& point, const char* unit) {
  std::ostringstream text;
  text << "(" << point.x() << ", " << point.y() << ", " << point.z() << ") " << unit;
  return text.str();
}

}  // namespace

AnnotationItem scan_item(const std::string& scan_path, const std::string& landmarks_path) {
  const fs::path scan(scan_path);
  const fs::path folder = scan.parent_path();
  AnnotationItem item;
  item.scan_path = scan_path;
  const bool sequence_frame = fs::absolute(scan).parent_path().parent_path().filename() == "sequences";
  if (sequence_frame) {
    item.frame_stem = scan.stem().string();
    item.landmarks_path = landmarks_path.empty() ? (folder / "landmarks.json").string() : landmarks_path;
  } else {
    item.landmarks_path =
        landmarks_path.empty() ? (folder / (scan.stem().string() + ".landmarks.json")).string() : landmarks_path;
  }
  const fs::path mesh = folder / "model.ply";
  if (fs::is_regular_file(mesh) && !fs::equivalent(mesh, scan)) item.mesh_path = mesh.string();
  return item;
}

AnnotationSession::AnnotationSession(const model::BodyModel& model, std::vector<AnnotationItem> items,
                                     model::Units units)
    : model_(model), items_(std::move(items)) {
  if (items_.empty()) throw Error("annotate: no scan to annotate");
  for (size_t i = 0; i < items_.size(); ++i) {
    const AnnotationItem& item = items_[i];
    LoadedScan loaded;
    // Read unscaled, so the page sees the file's own numbers; the unit is decided as --units says.
    loaded.points = cleaning::read_point_cloud(item.scan_path, model::Units::Metres).points;
    if (loaded.points.rows() == 0) throw file_error(item.scan_path, "the scan has no points");
    if (find_item(item.scan_path) != i) throw file_error(item.scan_path, "the scan is given twice");
    loaded.metres_per_unit = model::metres_per_unit(units, loaded.points);
    if (!item.mesh_path.empty()) {
      const model::TriangleMesh mesh = model::read_mesh(item.mesh_path);
      loaded.mesh_vertices = mesh.vertices / loaded.metres_per_unit;
      loaded.mesh_faces = mesh.faces;
    }
    scans_.push_back(std::move(loaded));
    saved_landmarks(i);
  }
}

std::optional<size_t> AnnotationSession::find_item(const std::string& path) const {
  std::error_code error;
  for (size_t i = 0; i < items_.size(); ++i) {
    if (fs::equivalent(path, items_[i].scan_path, error)) return i;
  }
  return std::nullopt;
}

registration::Landmarks AnnotationSession::saved_landmarks(size_t index) const {
  const AnnotationItem& item = items_[index];
  if (!fs::exists(item.landmarks_path)) return {};
  if (item.frame_stem.empty()) return registration::read_landmarks(item.landmarks_path, &model_);
  const auto frames = registration::read_sequence_landmarks(item.landmarks_path, &model_);
  const auto found = frames.find(item.frame_stem);
  return found == frames.end() ? registration::Landmarks{} : found->second;
}

json AnnotationSession::describe() const {
  json names = json::array();
  for (const auto& entry : model_.landmarks) names.push_back(entry.first);
  json items = json::array();
  const std::lock_guard<std::mutex> lock(files_mutex_);
  for (size_t i = 0; i < items_.size(); ++i) {
    const AnnotationItem& item = items_[i];
    const LoadedScan& scan = scans_[i];
    json landmarks = json::object();
    for (const auto& [name, point] : saved_landmarks(i)) {
      const Eigen::Vector3d p = point / scan.metres_per_unit;
      landmarks[name] = {p.x(), p.y(), p.z()};
    }
    items.push_back({{"scan", item.scan_path},
                     {"units", scan.metres_per_unit < 1.0 ? "mm" : "m"},
                     {"points", scan.points.rows()},
                     {"mesh", !item.mesh_path.empty()},
                     {"landmarks_path", item.landmarks_path},
                     {"frame", item.frame_stem},
                     {"note", item.note},
                     {"landmarks", landmarks}});
  }
  return {{"model", model_.name}, {"landmarks", names}, {"items", items}};
}

std::string AnnotationSession::scan_bytes(size_t index) const { return float32_bytes(scans_.at(index).points); }

std::string AnnotationSession::mesh_bytes(size_t index) const {
  const LoadedScan& scan = scans_.at(index);
  if (scan.mesh_vertices.rows() == 0) return {};
  std::string out = uint32_bytes(static_cast<std::uint32_t>(scan.mesh_vertices.rows())) +
                    uint32_bytes(static_cast<std::uint32_t>(scan.mesh_faces.rows())) +
                    float32_bytes(scan.mesh_vertices);
  for (Eigen::Index f = 0; f < scan.mesh_faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) out += uint32_bytes(static_cast<std::uint32_t>(scan.mesh_faces(f, c)));
  return out;
}

std::string AnnotationSession::save(size_t index, const json& request) {
  const AnnotationItem& item = items_.at(index);
  const LoadedScan& scan = scans_[index];
  const std::string source = "landmarks of " + item.scan_path;
  const registration::Landmarks landmarks = registration::parse_landmarks(request, source, &model_);
  if (landmarks.empty()) throw file_error(source, "no landmarks to save");
  const Eigen::Vector3d low = scan.points.colwise().minCoeff().transpose() * scan.metres_per_unit;
  const Eigen::Vector3d high = scan.points.colwise().maxCoeff().transpose() * scan.metres_per_unit;
  const double margin = 0.1 * (high - low).norm();
  const char* unit = scan.metres_per_unit < 1.0 ? "mm" : "m";
  for (const auto& [name, point] : landmarks) {
    if ((point.array() < low.array() - margin).any() || (point.array() > high.array() + margin).any()) {
      throw key_error(source, "landmarks." + name,
                      "the point " + point_text(point / scan.metres_per_unit, unit) +
                          " is outside the scan's bounding box " + point_text(low / scan.metres_per_unit, unit) +
                          " - " + point_text(high / scan.metres_per_unit, unit));
    }
  }
  const std::lock_guard<std::mutex> lock(files_mutex_);
  const registration::LandmarkUnits units = landmark_units(scan.metres_per_unit);
  if (item.frame_stem.empty()) {
    registration::write_landmarks(item.landmarks_path, landmarks, units);
  } else {
    registration::set_sequence_frame_landmarks(item.landmarks_path, item.frame_stem, landmarks, units, &model_);
  }
  return item.landmarks_path;
}

}  // namespace varen::tools
