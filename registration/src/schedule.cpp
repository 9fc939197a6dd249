#include "varen/registration/schedule.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"
#include "varen/model/io/model_files.h"

namespace varen::registration {
namespace {

using nlohmann::json;

void check_keys(const json& object, const std::set<std::string>& allowed, const std::string& source,
                const std::string& where) {
  if (!object.is_object()) throw key_error(source, where, "expected an object, got " + object.dump());
  for (const auto& item : object.items())
    if (!allowed.count(item.key())) {
      std::string list;
      for (const std::string& name : allowed) list += (list.empty() ? "" : ", ") + name;
      throw key_error(source, where.empty() ? item.key() : where + "." + item.key(), "unknown key (expected one of: " + list + ")");
    }
}

double number(const json& value, const std::string& source, const std::string& key, double min) {
  if (!value.is_number()) throw key_error(source, key, "expected a number, got " + value.dump());
  const double x = value.get<double>();
  if (!(x >= min)) throw key_error(source, key, "expected a number >= " + std::to_string(min) + ", got " + value.dump());
  return x;
}

int integer(const json& value, const std::string& source, const std::string& key, int min) {
  if (!value.is_number_integer() || value.get<long long>() < min)
    throw key_error(source, key, "expected an integer >= " + std::to_string(min) + ", got " + value.dump());
  return value.get<int>();
}

int body_joint(const model::BodyModel& model, const std::string& name, const std::string& source, const std::string& key) {
  for (int j = 1; j < model.num_joints(); ++j)
    if (model.joint_names[static_cast<size_t>(j)] == name) return j;
  throw key_error(source, key, "unknown joint '" + name + "' (not a body joint of model " + model.name + ")");
}

TermWeights parse_weights(const json& object, const std::string& source, const std::string& key) {
  check_keys(object, {"scan_to_mesh", "mesh_to_scan", "landmarks", "shape_prior", "pose_prior"}, source, key);
  TermWeights w;
  auto get = [&](const char* name, double& out) {
    if (object.contains(name)) out = number(object[name], source, key + "." + name, 0.0);
  };
  get("scan_to_mesh", w.scan_to_mesh);
  get("mesh_to_scan", w.mesh_to_scan);
  get("landmarks", w.landmarks);
  get("shape_prior", w.shape_prior);
  get("pose_prior", w.pose_prior);
  return w;
}

Stage parse_stage(const json& object, const std::string& source, const std::string& key, const model::BodyModel& model) {
  check_keys(object,
             {"name", "free", "resolution", "outer_iterations", "max_iterations", "weights", "max_distance_mm",
              "max_normal_angle_deg", "scan_samples", "mesh_samples", "robust_scale_mm", "scan_to_mesh_point_to_plane"},
             source, key);
  Stage stage;
  stage.name = object.value("name", key);
  if (!object.contains("weights")) throw key_error(source, key + ".weights", "missing");
  stage.weights = parse_weights(object["weights"], source, key + ".weights");
  if (!object.contains("free") || !object["free"].is_array())
    throw key_error(source, key + ".free", "expected a list of parameter groups or joint names");
  std::set<int> joints;
  for (const json& group : object["free"]) {
    if (!group.is_string()) throw key_error(source, key + ".free", "expected names, got " + group.dump());
    const std::string name = group.get<std::string>();
    if (name == "global_orient") stage.free_global_orient = true;
    else if (name == "transl") stage.free_transl = true;
    else if (name == "betas") stage.free_betas = true;
    else if (name == "body_pose")
      for (int j = 1; j < model.num_joints(); ++j) joints.insert(j);
    else
      joints.insert(body_joint(model, name, source, key + ".free"));
  }
  stage.free_joints.assign(joints.begin(), joints.end());
  if (!stage.free_global_orient && !stage.free_transl && !stage.free_betas && joints.empty())
    throw key_error(source, key + ".free", "frees no parameters");
  if (object.contains("resolution")) {
    const json& r = object["resolution"];
    if (r == "low") stage.resolution = model::Resolution::Low;
    else if (r == "full") stage.resolution = model::Resolution::Full;
    else throw key_error(source, key + ".resolution", "expected \"low\" or \"full\", got " + r.dump());
  }
  if (object.contains("outer_iterations")) stage.outer_iterations = integer(object["outer_iterations"], source, key + ".outer_iterations", 1);
  if (object.contains("max_iterations")) stage.max_iterations = integer(object["max_iterations"], source, key + ".max_iterations", 1);
  if (object.contains("max_distance_mm")) stage.max_distance = 1e-3 * number(object["max_distance_mm"], source, key + ".max_distance_mm", 0.0);
  if (object.contains("max_normal_angle_deg"))
    stage.max_normal_angle_deg = number(object["max_normal_angle_deg"], source, key + ".max_normal_angle_deg", 0.0);
  if (object.contains("scan_samples")) stage.scan_samples = integer(object["scan_samples"], source, key + ".scan_samples", 0);
  if (object.contains("robust_scale_mm")) {
    stage.robust_scale = 1e-3 * number(object["robust_scale_mm"], source, key + ".robust_scale_mm", 0.0);
    if (stage.robust_scale == 0.0) throw key_error(source, key + ".robust_scale_mm", "must be > 0");
  }
  if (object.contains("mesh_samples")) stage.mesh_samples = integer(object["mesh_samples"], source, key + ".mesh_samples", 0);
  if (object.contains("scan_to_mesh_point_to_plane")) {
    const json& value = object["scan_to_mesh_point_to_plane"];
    if (!value.is_boolean())
      throw key_error(source, key + ".scan_to_mesh_point_to_plane", "expected true or false, got " + value.dump());
    stage.scan_to_mesh_point_to_plane = value.get<bool>();
  }
  return stage;
}

}  // namespace

double robust_weight(RobustLoss loss, double distance, double scale) {
  const double u = distance / scale;
  switch (loss) {
    case RobustLoss::None:
      return 1.0;
    case RobustLoss::Huber:
      return u <= 1.0 ? 1.0 : 1.0 / u;
    case RobustLoss::Cauchy:
      return 1.0 / (1.0 + u * u);
    case RobustLoss::SoftL1:
      return 1.0 / std::sqrt(1.0 + u * u);
  }
  return 1.0;
}

Schedule parse_schedule(const json& document, const std::string& source, const model::BodyModel& model) {
  check_keys(document, {"description", "pose_prior_epsilon", "joint_prior_weights", "robust_loss", "robust_scale_mm", "stages"},
             source, "");
  Schedule schedule;
  schedule.source = source;
  schedule.joint_prior_weights.assign(static_cast<size_t>(model.num_joints()), 1.0);
  if (document.contains("pose_prior_epsilon")) {
    schedule.pose_prior_epsilon = number(document["pose_prior_epsilon"], source, "pose_prior_epsilon", 0.0);
    if (schedule.pose_prior_epsilon == 0.0) throw key_error(source, "pose_prior_epsilon", "must be > 0");
  }
  if (document.contains("joint_prior_weights")) {
    const json& weights = document["joint_prior_weights"];
    if (!weights.is_object()) throw key_error(source, "joint_prior_weights", "expected an object of joint name -> weight");
    for (const auto& item : weights.items()) {
      const std::string key = "joint_prior_weights." + item.key();
      schedule.joint_prior_weights[static_cast<size_t>(body_joint(model, item.key(), source, key))] =
          number(item.value(), source, key, 0.0);
    }
  }
  if (document.contains("robust_loss")) {
    const json& loss = document["robust_loss"];
    if (loss == "none") schedule.robust_loss = RobustLoss::None;
    else if (loss == "huber") schedule.robust_loss = RobustLoss::Huber;
    else if (loss == "cauchy") schedule.robust_loss = RobustLoss::Cauchy;
    else if (loss == "soft_l1") schedule.robust_loss = RobustLoss::SoftL1;
    else throw key_error(source, "robust_loss", "expected \"none\", \"huber\", \"cauchy\" or \"soft_l1\", got " + loss.dump());
  }
  if (document.contains("robust_scale_mm")) {
    schedule.robust_scale = 1e-3 * number(document["robust_scale_mm"], source, "robust_scale_mm", 0.0);
    if (schedule.robust_scale == 0.0) throw key_error(source, "robust_scale_mm", "must be > 0");
  }
  if (!document.contains("stages") || !document["stages"].is_array() || document["stages"].empty())
    throw key_error(source, "stages", "expected a non-empty list of stages");
  for (size_t s = 0; s < document["stages"].size(); ++s)
    schedule.stages.push_back(parse_stage(document["stages"][s], source, "stages[" + std::to_string(s) + "]", model));
  return schedule;
}

Schedule read_schedule(const std::string& path, const model::BodyModel& model) {
  const std::string text = read_file(path);
  json document;
  try {
    document = json::parse(text);
  } catch (const json::parse_error& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  return parse_schedule(document, path, model);
}

std::string shipped_schedule_path(const std::string& name) {
  return std::string(VAREN_SOURCE_DIR) + "/share/configs/" + name + ".json";
}

}  // namespace varen::registration
