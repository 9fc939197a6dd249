#include "varen/tools/batch/item_files.h"

#include <filesystem>

#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/params_io.h"
#include "varen/model/io/personal_shape_io.h"
#include "varen/tools/batch/export_screening.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

const char* const kItemFiles[] = {"params.json", "model.ply",   "scan.ply",
                                   "cleaned.ply", "refined.ply", "personal_shape.npy"};

void prepare_dir(const std::string& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw file_error(dir, "cannot create the output folder: " + error.message());
  // write_file_atomically's temporary names ("<name>.tmp-<pid>") of a run that was killed.
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(entry.path(), error);
}

bool has_flag(const nlohmann::json& metrics, const std::string& name) {
  const nlohmann::json flags = metrics.value("flags", nlohmann::json::array());
  if (!flags.is_array()) return false;
  for (const nlohmann::json& flag : flags)
    if (flag.is_object() && flag.value("name", "") == name) return true;
  return false;
}

}  // namespace

nlohmann::json fingerprint_json(const RunFingerprint& fingerprint) {
  return {{"model_crc32", fingerprint.model_crc32},
          {"config_crc32", fingerprint.config_crc32},
          {"threads", fingerprint.threads}};
}

void write_item_files(const std::string& dir, const model::BodyModel& model, const model::Params& params,
                      const model::PointCloud& scan, const model::PointCloud& cleaned,
                      const Eigen::MatrixX3d* refined, const Eigen::MatrixX3d* personal_shape) {
  prepare_dir(dir);
  const fs::path base(dir);
  fs::remove(base / "metrics.json");
  fs::remove(base / "refined.ply");
  fs::remove(base / "personal_shape.npy");
  model::write_params((base / "params.json").string(), params, model);
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, params).vertices;
  mesh.faces = model.faces;
  model::write_mesh_ply((base / "model.ply").string(), mesh);
  cleaning::write_point_cloud_ply((base / "scan.ply").string(), scan);
  cleaning::write_point_cloud_ply((base / "cleaned.ply").string(), cleaned);
  if (refined) {
    mesh.vertices = *refined;
    model::write_mesh_ply((base / "refined.ply").string(), mesh);
  }
  if (personal_shape) model::write_personal_shape((base / "personal_shape.npy").string(), *personal_shape, model);
}

void write_item_metrics(const std::string& dir, const nlohmann::json& metrics) {
  write_file_atomically((fs::path(dir) / "metrics.json").string(), metrics.dump(2) + "\n");
}

void write_item_failure(const std::string& dir, const nlohmann::json& metrics) {
  prepare_dir(dir);
  std::error_code error;
  for (const char* file : kItemFiles) fs::remove(fs::path(dir) / file, error);
  write_file_atomically((fs::path(dir) / "metrics.json").string(), metrics.dump(2) + "\n");
}

std::optional<nlohmann::json> read_item_metrics(const std::string& dir) {
  const fs::path path = fs::path(dir) / "metrics.json";
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return std::nullopt;
  try {
    nlohmann::json metrics = nlohmann::json::parse(read_file(path.string()));
    if (!metrics.is_object()) return std::nullopt;
    return metrics;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

ItemReuse read_reusable_item_outputs(const std::string& dir, const model::BodyModel& model,
                                     const RunFingerprint& fingerprint, const ItemInputs& inputs, int scan_points) {
  std::error_code error;
  if (!fs::is_regular_file(fs::path(dir) / "metrics.json", error)) return {std::nullopt, "missing"};
  const std::optional<nlohmann::json> metrics = read_item_metrics(dir);
  if (!metrics) return {std::nullopt, "incomplete (metrics.json unreadable)"};
  if (metrics->value("status", "") != "ok") return {std::nullopt, "failed earlier"};
  if (metrics->value("run", nlohmann::json()) != fingerprint_json(fingerprint))
    return {std::nullopt, "model, config or threads changed"};
  const std::string changed = inputs_change(metrics->value("inputs", nlohmann::json()), inputs);
  if (!changed.empty()) return {std::nullopt, changed};
  const fs::path base(dir);
  std::string file;  // The file being checked, named by the reason when it fails.
  const auto incomplete = [&] { return ItemReuse{std::nullopt, "incomplete (" + file + " unreadable)"}; };
  try {
    file = "params.json";
    ItemOutputs outputs{*metrics, model::read_params((base / file).string(), model), std::nullopt};
    file = "model.ply";
    if (model::read_mesh((base / file).string()).num_vertices() != model.num_vertices()) return incomplete();
    file = "refined.ply";
    if (metrics->contains("refine") && model::read_mesh((base / file).string()).num_vertices() != model.num_vertices())
      return incomplete();
    file = "cleaned.ply";
    if (cleaning::read_point_cloud((base / file).string(), model::Units::Metres).size() != scan_points)
      return incomplete();
    // A post-cleaning that kept fewer points than scan_points wrote them all (flagged too_few_points).
    const bool short_scan = has_flag(*metrics, kTooFewPointsFlag);
    const int expected =
        short_scan ? metrics->value("postclean", nlohmann::json::object()).value("kept_points", -1) : scan_points;
    file = "scan.ply";
    if (cleaning::read_point_cloud((base / file).string(), model::Units::Metres).size() != expected)
      return incomplete();
    file = "personal_shape.npy";
    if (metrics->contains("personal_shape"))
      outputs.personal_shape = model::read_personal_shape((base / file).string(), model);
    return {std::move(outputs), ""};
  } catch (const Error&) {
    return incomplete();
  }
}

}  // namespace varen::tools
