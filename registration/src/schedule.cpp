#include "varen/registration/schedule.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/config_names.h"
#include "varen/model/io/json_config.h"
#include "varen/model/io/model_files.h"

namespace varen::registration {
namespace {

using model::JsonField;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

double number_at_least(const JsonField& field, double min) {
  const double x = field.number();
  if (!(x >= min)) throw field.error("expected a number >= " + std::to_string(min) + ", got " + field.value().dump());
  return x;
}

int integer_at_least(const JsonField& field, int min) {
  const int n = field.integer();
  if (n < min) throw field.error("expected an integer >= " + std::to_string(min) + ", got " + field.value().dump());
  return n;
}

// The body joint (not the root) `name` names at `field`; -1 for a VAREN joint the model lacks
// (config_names.h).
int body_joint(const model::BodyModel& model, const std::string& name, const JsonField& field) {
  const int j = model::config_joint(model, name, field.source(), field.path());
  if (j == 0) throw field.error("joint '" + name + "' is the root of model " + model.name + ", not a body joint");
  return j;
}

LimbRestarts parse_limb_restarts(const JsonField& object, const model::BodyModel& model) {
  object.expect_keys({"trigger_mm", "cap_mm", "passes", "scan_samples", "axis", "limbs"});
  LimbRestarts restarts;
  if (object.has("trigger_mm")) restarts.trigger = 1e-3 * number_at_least(object["trigger_mm"], 0.0);
  if (object.has("cap_mm")) {
    restarts.cap = 1e-3 * number_at_least(object["cap_mm"], 0.0);
    if (restarts.cap == 0.0) throw object["cap_mm"].error("must be > 0");
  }
  if (object.has("passes")) restarts.passes = integer_at_least(object["passes"], 1);
  if (object.has("scan_samples")) restarts.scan_samples = integer_at_least(object["scan_samples"], 0);
  const int axis = object.has("axis") ? object["axis"].name_of<int>({{"x", 0}, {"y", 1}, {"z", 2}}, "axis") : 2;
  if (!object.has("limbs")) return restarts;
  for (const JsonField& limb : object["limbs"].elements()) {
    if (!limb.value().is_object() || limb.value().empty())
      throw limb.error("expected an object of joint name -> list of degrees");
    std::vector<std::pair<int, std::vector<double>>> joints;
    for (const auto& [name, degrees] : limb.members()) {
      const int j = body_joint(model, name, degrees);
      if (j < 0) continue;
      std::vector<double> angles;
      for (const JsonField& angle : degrees.elements()) angles.push_back(angle.number() * kPi / 180.0);
      if (angles.empty()) throw degrees.error("expected a non-empty list of degrees");
      joints.emplace_back(j, angles);
    }
    if (joints.empty()) continue;
    std::sort(joints.begin(), joints.end());
    LimbRestart restart;
    restart.axis = axis;
    for (auto& [j, angles] : joints) {
      restart.joints.push_back(j);
      restart.angles.push_back(std::move(angles));
    }
    restarts.limbs.push_back(std::move(restart));
  }
  return restarts;
}

TermWeights parse_weights(const JsonField& object) {
  object.expect_keys({"scan_to_mesh", "mesh_to_scan", "landmarks", "shape_prior", "pose_prior"});
  TermWeights w;
  auto get = [&](const char* name, double& out) {
    if (object.has(name)) out = number_at_least(object[name], 0.0);
  };
  get("scan_to_mesh", w.scan_to_mesh);
  get("mesh_to_scan", w.mesh_to_scan);
  get("landmarks", w.landmarks);
  get("shape_prior", w.shape_prior);
  get("pose_prior", w.pose_prior);
  return w;
}

Stage parse_stage(const JsonField& object, const model::BodyModel& model) {
  object.expect_keys({"name", "free", "resolution", "outer_iterations", "max_iterations", "weights", "max_distance_mm",
                      "max_normal_angle_deg", "scan_samples", "mesh_samples", "robust_scale_mm",
                      "scan_to_mesh_point_to_plane", "tolerance_mm"});
  Stage stage;
  stage.name = object.has("name") ? object["name"].text() : object.path();
  stage.weights = parse_weights(object["weights"]);
  const JsonField free = object["free"];
  if (!free.value().is_array()) throw free.error("expected a list of parameter groups or joint names");
  std::set<int> joints;
  for (const JsonField& group : free.elements()) {
    const std::string name = group.text();
    if (name == "global_orient")
      stage.free_global_orient = true;
    else if (name == "transl")
      stage.free_transl = true;
    else if (name == "betas")
      stage.free_betas = true;
    else if (name == "body_pose")
      for (int j = 1; j < model.num_joints(); ++j) joints.insert(j);
    else if (const int j = body_joint(model, name, free); j > 0)
      joints.insert(j);
  }
  stage.free_joints.assign(joints.begin(), joints.end());
  if (!stage.free_global_orient && !stage.free_transl && !stage.free_betas && joints.empty())
    throw free.error("frees no parameters");
  if (object.has("resolution"))
    stage.resolution = object["resolution"].name_of<model::Resolution>(
        {{"low", model::Resolution::Low}, {"full", model::Resolution::Full}}, "resolution");
  if (object.has("outer_iterations")) stage.outer_iterations = integer_at_least(object["outer_iterations"], 1);
  if (object.has("max_iterations")) stage.max_iterations = integer_at_least(object["max_iterations"], 1);
  if (object.has("max_distance_mm")) stage.max_distance = 1e-3 * number_at_least(object["max_distance_mm"], 0.0);
  if (object.has("max_normal_angle_deg"))
    stage.max_normal_angle_deg = number_at_least(object["max_normal_angle_deg"], 0.0);
  if (object.has("scan_samples")) stage.scan_samples = integer_at_least(object["scan_samples"], 0);
  if (object.has("robust_scale_mm")) {
    stage.robust_scale = 1e-3 * number_at_least(object["robust_scale_mm"], 0.0);
    if (stage.robust_scale == 0.0) throw object["robust_scale_mm"].error("must be > 0");
  }
  if (object.has("mesh_samples")) stage.mesh_samples = integer_at_least(object["mesh_samples"], 0);
  if (object.has("tolerance_mm")) stage.tolerance = 1e-3 * number_at_least(object["tolerance_mm"], 0.0);
  if (object.has("scan_to_mesh_point_to_plane"))
    stage.scan_to_mesh_point_to_plane = object["scan_to_mesh_point_to_plane"].boolean();
  return stage;
}

FitAcceptance parse_acceptance(const JsonField& object) {
  object.expect_keys({"max_scan_to_mesh_mm", "max_landmark_distance_mm"});
  FitAcceptance acceptance;
  auto get = [&](const char* name, double& out) {
    if (!object.has(name)) return;
    out = object[name].number();
    if (!(out > 0.0)) throw object[name].error("expected a positive distance in millimetres");
  };
  get("max_scan_to_mesh_mm", acceptance.max_scan_to_mesh_mm);
  get("max_landmark_distance_mm", acceptance.max_landmark_distance_mm);
  return acceptance;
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
  const JsonField root(document, source);
  root.expect_keys({"description", "pose_prior_epsilon", "joint_prior_weights", "robust_loss", "robust_scale_mm",
                    "landmark_tolerance_mm", "limb_restarts", "stages", "acceptance"});
  Schedule schedule;
  schedule.source = source;
  schedule.joint_prior_weights.assign(static_cast<size_t>(model.num_joints()), Eigen::Vector3d::Ones());
  if (root.has("pose_prior_epsilon")) {
    schedule.pose_prior_epsilon = number_at_least(root["pose_prior_epsilon"], 0.0);
    if (schedule.pose_prior_epsilon == 0.0) throw root["pose_prior_epsilon"].error("must be > 0");
  }
  if (root.has("joint_prior_weights")) {
    const JsonField weights = root["joint_prior_weights"];
    if (!weights.value().is_object())
      throw weights.error("expected an object of joint name -> weight or [x, y, z] weights");
    for (const auto& [name, weight] : weights.members()) {
      Eigen::Vector3d value;
      if (weight.value().is_array()) {
        const std::vector<JsonField> axes = weight.elements();
        if (axes.size() != 3) throw weight.error("expected a number or [x, y, z], got " + weight.value().dump());
        for (int c = 0; c < 3; ++c) value[c] = number_at_least(axes[static_cast<size_t>(c)], 0.0);
      } else {
        value.setConstant(number_at_least(weight, 0.0));
      }
      if (const int j = body_joint(model, name, weight); j > 0) schedule.joint_prior_weights[static_cast<size_t>(j)] = value;
    }
  }
  if (root.has("robust_loss"))
    schedule.robust_loss = root["robust_loss"].name_of<RobustLoss>({{"none", RobustLoss::None},
                                                                    {"huber", RobustLoss::Huber},
                                                                    {"cauchy", RobustLoss::Cauchy},
                                                                    {"soft_l1", RobustLoss::SoftL1}},
                                                                   "robust loss");
  if (root.has("robust_scale_mm")) {
    schedule.robust_scale = 1e-3 * number_at_least(root["robust_scale_mm"], 0.0);
    if (schedule.robust_scale == 0.0) throw root["robust_scale_mm"].error("must be > 0");
  }
  if (root.has("landmark_tolerance_mm"))
    schedule.landmark_tolerance = 1e-3 * number_at_least(root["landmark_tolerance_mm"], 0.0);
  if (root.has("limb_restarts")) schedule.limb_restarts = parse_limb_restarts(root["limb_restarts"], model);
  if (root.has("acceptance")) schedule.acceptance = parse_acceptance(root["acceptance"]);
  const JsonField stages = root["stages"];
  if (!stages.value().is_array() || stages.value().empty()) throw stages.error("expected a non-empty list of stages");
  for (const JsonField& stage : stages.elements()) schedule.stages.push_back(parse_stage(stage, model));
  return schedule;
}

Schedule read_schedule(const std::string& path, const model::BodyModel& model) {
  return parse_schedule(model::read_json_file(path), path, model);
}

std::string shipped_schedule_path(const std::string& name) {
  return std::string(VAREN_SOURCE_DIR) + "/share/configs/" + name + ".json";
}

}  // namespace varen::registration
