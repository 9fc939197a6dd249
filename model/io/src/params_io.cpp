#include "varen/model/io/params_io.h"

#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/json_config.h"
#include "varen/model/model_frame.h"

namespace varen::model {
namespace {

using nlohmann::json;

// smplx tensors dumped with .tolist() carry a batch dimension of one: [[...]].
const json& unbatched(const json& value) {
  if (value.is_array() && value.size() == 1 && value[0].is_array()) return value[0];
  return value;
}

// The parse never yields a non-finite number: NaN, Infinity (what Python's json.dump writes for
// them) and overflowing literals fail it, with the key they stand at.
double number(const json& value, const std::string& path, const std::string& key) {
  if (!value.is_number()) throw key_error(path, key, "expected a number, got " + value.dump());
  return value.get<double>();
}

std::vector<double> numbers(const json& value, const std::string& path, const std::string& key) {
  if (!value.is_array()) throw key_error(path, key, "expected a list of numbers, got " + value.dump().substr(0, 80));
  std::vector<double> out;
  for (size_t i = 0; i < value.size(); ++i) out.push_back(number(value[i], path, key + "[" + std::to_string(i) + "]"));
  return out;
}

Eigen::Vector3d vector3(const json& value, const std::string& path, const std::string& key) {
  const std::vector<double> values = numbers(unbatched(value), path, key);
  if (values.size() != 3) throw key_error(path, key, "expected 3 numbers, got " + std::to_string(values.size()));
  return Eigen::Vector3d(values[0], values[1], values[2]);
}

Eigen::MatrixX3d body_pose(const json& value, int rows, const std::string& path) {
  const json& pose = unbatched(value);
  const std::string expected =
      "expected " + std::to_string(rows) + " rows of [x, y, z] or " + std::to_string(3 * rows) + " numbers";
  if (!pose.is_array()) throw key_error(path, "body_pose", expected);
  Eigen::MatrixX3d out(rows, 3);
  if (!pose.empty() && pose[0].is_array()) {
    if (static_cast<int>(pose.size()) != rows)
      throw key_error(path, "body_pose", expected + ", got " + std::to_string(pose.size()) + " rows");
    for (int r = 0; r < rows; ++r)
      out.row(r) = vector3(pose[r], path, "body_pose[" + std::to_string(r) + "]").transpose();
    return out;
  }
  const std::vector<double> flat = numbers(pose, path, "body_pose");
  if (static_cast<int>(flat.size()) != 3 * rows)
    throw key_error(path, "body_pose", expected + ", got " + std::to_string(flat.size()) + " numbers");
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = flat[3 * r + c];
  return out;
}

void check_joint_names(const json& value, const BodyModel& model, const std::string& path) {
  const int expected = model.num_joints() - 1;
  if (!value.is_array() || static_cast<int>(value.size()) != expected)
    throw key_error(path, "joint_names",
                    "expected the " + std::to_string(expected) + " names of joints 1.." + std::to_string(expected) +
                        " of model '" + model.name + "'");
  for (int i = 0; i < expected; ++i) {
    const std::string& want = model.joint_names[i + 1];
    if (!value[i].is_string() || value[i].get<std::string>() != want)
      throw key_error(path, "joint_names",
                      "entry " + std::to_string(i) + " is " + value[i].dump() + ", but joint " + std::to_string(i + 1) +
                          " of model '" + model.name + "' is '" + want + "'");
  }
}

std::string numbers_text(const Eigen::Ref<const Eigen::VectorXd>& values) {
  return json(std::vector<double>(values.data(), values.data() + values.size())).dump();
}

}  // namespace

Params read_params(const std::string& path, const BodyModel& model) {
  const json document = read_json_file(path);
  if (!document.is_object())
    throw file_error(path, "expected a JSON object of smplx parameters (betas, global_orient, transl, body_pose)");
  JsonField(document, path).expect_keys({"model", "betas", "global_orient", "transl", "body_pose", "joint_names"});
  if (document.contains("model")) {
    const json& name = document["model"];
    if (!name.is_string()) throw key_error(path, "model", "expected the model's name as a string");
    if (name.get<std::string>() != model.name)
      throw key_error(path, "model",
                      "the parameters are for model '" + name.get<std::string>() + "', not '" + model.name + "'");
  }
  if (document.contains("joint_names")) check_joint_names(document["joint_names"], model, path);

  Params params = Params::zero(model);
  if (document.contains("global_orient"))
    params.global_orient = vector3(document["global_orient"], path, "global_orient");
  if (document.contains("transl")) params.transl = vector3(document["transl"], path, "transl");
  if (document.contains("body_pose")) params.body_pose = body_pose(document["body_pose"], model.num_joints() - 1, path);
  if (document.contains("betas")) {
    const std::vector<double> betas = numbers(unbatched(document["betas"]), path, "betas");
    if (static_cast<int>(betas.size()) > model.num_betas())
      throw key_error(path, "betas",
                      "has " + std::to_string(betas.size()) + " values, but model '" + model.name + "' has " +
                          std::to_string(model.num_betas()) + " betas");
    for (size_t i = 0; i < betas.size(); ++i) params.betas[static_cast<Eigen::Index>(i)] = betas[i];
  }
  return params_from_own_frame(model, params);
}

void write_params(const std::string& path, const Params& params, const BodyModel& model) {
  const int rows = model.num_joints() - 1;
  if (params.body_pose.rows() != rows)
    throw key_error(path, "body_pose",
                    "expected " + std::to_string(rows) + " rows for model '" + model.name + "', got " +
                        std::to_string(params.body_pose.rows()));
  if (params.betas.size() > model.num_betas())
    throw key_error(path, "betas",
                    "has " + std::to_string(params.betas.size()) + " values, but model '" + model.name + "' has " +
                        std::to_string(model.num_betas()));
  if (!params.global_orient.allFinite()) throw key_error(path, "global_orient", "is not finite");
  if (!params.transl.allFinite()) throw key_error(path, "transl", "is not finite");
  if (!params.body_pose.allFinite()) throw key_error(path, "body_pose", "is not finite");
  if (!params.betas.allFinite()) throw key_error(path, "betas", "is not finite");

  const Params own = params_in_own_frame(model, params);
  // Laid out by hand so a file reads like the smplx call it stands for: one key per line, one
  // joint per body_pose line. Numbers are nlohmann's shortest round-trip text.
  std::string out = "{\n";
  out += "  \"model\": " + json(model.name).dump() + ",\n";
  out += "  \"betas\": " + numbers_text(own.betas) + ",\n";
  out += "  \"global_orient\": " + numbers_text(own.global_orient) + ",\n";
  out += "  \"transl\": " + numbers_text(own.transl) + ",\n";
  out += "  \"body_pose\": [";
  for (int r = 0; r < rows; ++r) {
    const Eigen::Vector3d row = own.body_pose.row(r).transpose();
    out += (r ? ",\n    " : "\n    ") + numbers_text(row);
  }
  out += rows ? "\n  ],\n" : "],\n";
  std::vector<std::string> names(model.joint_names.begin() + (model.joint_names.empty() ? 0 : 1),
                                 model.joint_names.end());
  out += "  \"joint_names\": " + json(names).dump() + "\n}\n";
  write_file_atomically(path, out);
}

}  // namespace varen::model
