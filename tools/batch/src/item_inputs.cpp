#include "varen/tools/batch/item_inputs.h"

#include <filesystem>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/tools/batch/content_hash.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

nlohmann::json numbers(const Eigen::VectorXd& values) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < values.size(); ++i) out.push_back(values[i]);
  return out;
}

// `path` spelled from the real folder it names (symbolic links resolved), so two spellings of
// one folder compare equal.
fs::path resolved(const std::string& path) {
  std::error_code error;
  const fs::path real = fs::weakly_canonical(fs::absolute(path), error);
  return error ? fs::absolute(path).lexically_normal() : real;
}

}  // namespace

nlohmann::json item_inputs_json(const ItemInputs& inputs) {
  nlohmann::json out = {{"scan_crc32", inputs.scan_crc32}, {"landmarks_crc32", inputs.landmarks_crc32}};
  if (inputs.prototype_crc32) out["prototype_crc32"] = *inputs.prototype_crc32;
  if (inputs.start_crc32) out["start_crc32"] = *inputs.start_crc32;
  out["dataset_path"] = {{"root", inputs.dataset_root}, {"scan", inputs.scan_path}};
  return out;
}

ItemInputs item_inputs(const std::string& dataset_root, const std::string& out_dir, const std::string& scan_path,
                       const registration::Landmarks& landmarks) {
  ItemInputs inputs;
  try {
    inputs.scan_crc32 = file_crc32_hex(scan_path);
  } catch (const Error&) {
    inputs.scan_crc32.clear();
  }
  inputs.landmarks_crc32 = landmarks_crc32(landmarks);
  inputs.dataset_root = resolved(dataset_root).lexically_relative(resolved(out_dir)).generic_string();
  inputs.scan_path = fs::path(scan_path)
                         .lexically_normal()
                         .lexically_relative(fs::path(dataset_root).lexically_normal())
                         .generic_string();
  return inputs;
}

std::string landmarks_crc32(const registration::Landmarks& landmarks) {
  nlohmann::json values = nlohmann::json::object();  // Keys in name order.
  for (const auto& [name, point] : landmarks) values[name] = {point.x(), point.y(), point.z()};
  return crc32_hex(values.dump());
}

std::string start_crc32(const model::Params& start, const model::BodyModel& model, bool placed_rigidly) {
  Eigen::VectorXd betas = Eigen::VectorXd::Zero(std::max<Eigen::Index>(model.num_betas(), start.betas.size()));
  betas.head(start.betas.size()) = start.betas;
  const Eigen::MatrixXd pose = start.body_pose;
  const nlohmann::json values = {{"betas", numbers(betas)},
                                 {"global_orient", numbers(start.global_orient)},
                                 {"transl", numbers(start.transl)},
                                 {"body_pose", numbers(Eigen::Map<const Eigen::VectorXd>(pose.data(), pose.size()))},
                                 {"placed_rigidly", placed_rigidly}};
  return crc32_hex(values.dump());
}

std::string prototype_crc32(const std::string& dir, bool has_personal_shape) {
  std::string bytes = read_file((fs::path(dir) / "params.json").string());
  if (has_personal_shape) bytes += read_file((fs::path(dir) / "personal_shape.npy").string());
  return crc32_hex(bytes);
}

std::string inputs_change(const nlohmann::json& recorded, const ItemInputs& current) {
  if (!recorded.is_object()) return "no input fingerprint";
  const nlohmann::json now = item_inputs_json(current);
  const auto differs = [&](const char* key) {
    return recorded.value(key, nlohmann::json()) != now.value(key, nlohmann::json());
  };
  if (differs("dataset_path")) return "dataset path changed";
  if (differs("scan_crc32")) return "scan changed";
  if (differs("landmarks_crc32")) return "landmarks changed";
  if (differs("prototype_crc32")) return "prototype changed";
  if (differs("start_crc32")) return "start changed";
  return "";
}

}  // namespace varen::tools
