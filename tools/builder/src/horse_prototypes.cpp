#include "varen/tools/builder/horse_prototypes.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "varen/model/io/json_config.h"
#include "varen/tools/builder/bone_scaling.h"

namespace varen::tools {
namespace {

using model::JsonField;

const std::string kKey = "shape_variation";

// Uniform in [low, high] from the raw 32-bit output, so the sequence does not depend on the
// standard library's distribution implementation.
double uniform(std::mt19937& random, double low, double high) {
  return low + (high - low) * (static_cast<double>(random()) / 4294967296.0);
}

// A name that selects joints: the joint itself, or both sides of a paired joint when the name
// lacks its side letter ("FLeg1" selects LFLeg1 and RFLeg1, "Ear" LEar and REar).
std::vector<int> joints_named(const std::vector<std::string>& joint_names, const std::string& name) {
  std::vector<int> out;
  for (size_t j = 0; j < joint_names.size(); ++j) {
    if (joint_names[j] == name || joint_names[j] == "L" + name || joint_names[j] == "R" + name) {
      out.push_back(static_cast<int>(j));
    }
  }
  return out;
}

// J x 3 relative scale changes per unit of a factor.
Eigen::MatrixX3d parse_effects(const JsonField& effects, const model::BodyModel& rig) {
  if (!effects.value().is_object()) throw effects.error("expected an object {joint: [along, depth, width]}");
  Eigen::MatrixX3d out = Eigen::MatrixX3d::Zero(rig.num_joints(), 3);
  for (const auto& [name, value] : effects.members()) {
    const std::vector<int> joints = joints_named(rig.joint_names, name);
    if (joints.empty()) throw value.error("not a joint of the rig (nor a side-less name of a pair of joints)");
    const Eigen::VectorXd effect = value.numbers(3);
    for (int j : joints) out.row(j) += effect.transpose();
  }
  return out;
}

// Lowest vertex of each standing leg back to the floor, the shift blended by the leg's weights.
void stand_on_floor(const model::BodyModel& rig, const std::vector<int>& legs, double floor, Eigen::MatrixX3d& vertices,
                    Eigen::MatrixX3d& joints) {
  const int J = rig.num_joints();
  for (int leg : legs) {
    std::vector<bool> in_leg(J, false);
    in_leg[leg] = true;
    for (int j = leg + 1; j < J; ++j) in_leg[j] = rig.parents[j] >= 0 && in_leg[rig.parents[j]];
    Eigen::VectorXd weight = Eigen::VectorXd::Zero(rig.num_vertices());
    double lowest = std::numeric_limits<double>::infinity();
    for (int v = 0; v < rig.num_vertices(); ++v) {
      for (model::SparseRowMatrix::InnerIterator it(rig.lbs_weights, v); it; ++it) {
        if (in_leg[it.col()]) weight(v) += it.value();
      }
      if (weight(v) > 0.5) lowest = std::min(lowest, vertices(v, 1));
    }
    if (!std::isfinite(lowest)) continue;
    const double lift = floor - lowest;
    vertices.col(1) += lift * weight;
    for (int j = 0; j < J; ++j) {
      if (in_leg[j]) joints(j, 1) += lift;
    }
  }
}

}  // namespace

HorsePrototypes generate_horse_prototypes(const model::BodyModel& rig, const nlohmann::json& shape_variation,
                                          const std::string& source) {
  const int J = rig.num_joints();
  const JsonField variation(shape_variation, source, kKey);
  const std::uint32_t seed = static_cast<std::uint32_t>(variation["seed"].integer());
  const std::string height_landmark = variation["height_landmark"].text();
  int height_vertex = -1;
  try {
    height_vertex = rig.landmark_vertex(height_landmark);
  } catch (const Error& error) {
    throw variation["height_landmark"].error(error.what());
  }
  std::vector<int> legs;
  for (const std::string& name : variation["standing_legs"].texts()) {
    try {
      legs.push_back(rig.joint_index(name));
    } catch (const Error& error) {
      throw variation["standing_legs"].error(error.what());
    }
  }
  const Eigen::MatrixX3d build_effects = parse_effects(variation["build_effects"], rig);
  std::vector<Eigen::MatrixX3d> factor_effects;
  HorsePrototypes result;
  result.factor_names = {"size", "build"};
  for (const JsonField& factor : variation["factors"].elements()) {
    factor.expect_keys({"name", "effects"});
    result.factor_names.push_back(factor["name"].text());
    factor_effects.push_back(parse_effects(factor["effects"], rig));
  }

  // Sample heights and builds per breed, then the independent factors, all from one stream.
  std::mt19937 random(seed);
  std::vector<double> heights, builds;
  const std::vector<JsonField> breeds = variation["breeds"].elements();
  if (breeds.empty()) throw variation["breeds"].error("expected at least one breed");
  for (const JsonField& breed : breeds) {
    breed.expect_keys({"name", "count", "withers_height", "build"});
    const std::string name = breed["name"].text();
    const int count = breed["count"].integer();
    if (count < 0) throw breed["count"].error("expected a non-negative integer");
    const Eigen::VectorXd height = breed["withers_height"].numbers(2);
    const Eigen::VectorXd build = breed["build"].numbers(2);
    if (!(height(0) > 0.0 && height(1) >= height(0))) {
      throw breed["withers_height"].error("expected [min, max] with 0 < min <= max (metres)");
    }
    for (int n = 0; n < count; ++n) {
      heights.push_back(uniform(random, height(0), height(1)));
      builds.push_back(uniform(random, build(0), build(1)));
      result.breeds.push_back(name);
    }
  }
  const int N = static_cast<int>(heights.size());
  if (N < 2) throw variation["breeds"].error("expected at least 2 horses in all");
  const int F = static_cast<int>(result.factor_names.size());
  result.factors.resize(N, F);
  for (int n = 0; n < N; ++n) {
    result.factors(n, 1) = builds[n];
    for (int f = 2; f < F; ++f) result.factors(n, f) = uniform(random, -1.0, 1.0);
  }
  const double mean_height = Eigen::Map<const Eigen::VectorXd>(heights.data(), N).mean();
  for (int n = 0; n < N; ++n) result.factors(n, 0) = heights[n] / mean_height;
  for (int f = 1; f < F; ++f) result.factors.col(f).array() -= result.factors.col(f).mean();

  const Eigen::RowVector3d root = (rig.J_regressor * rig.v_template).row(0);
  const double floor = rig.v_template.col(1).minCoeff();
  const Eigen::RowVector3d scale_centre(root.x(), floor, root.z());
  result.withers_heights.resize(N);
  for (int n = 0; n < N; ++n) {
    Eigen::MatrixX3d scales = Eigen::MatrixX3d::Ones(J, 3) + result.factors(n, 1) * build_effects;
    for (int f = 2; f < F; ++f) scales += result.factors(n, f) * factor_effects[f - 2];
    if (scales.minCoeff() <= 0.2) {
      throw variation.error("effects shrink a part below 20% of its size; reduce build_effects or factors");
    }
    ScaledBones horse = scale_bones(rig, scales);
    stand_on_floor(rig, legs, floor, horse.vertices, horse.joints);
    const double size = result.factors(n, 0);
    horse.vertices = ((horse.vertices.rowwise() - scale_centre) * size).rowwise() + scale_centre;
    horse.joints = ((horse.joints.rowwise() - scale_centre) * size).rowwise() + scale_centre;
    result.withers_heights(n) = horse.vertices(height_vertex, 1) - floor;
    result.vertices.push_back(std::move(horse.vertices));
    result.joints.push_back(std::move(horse.joints));
  }
  return result;
}

}  // namespace varen::tools
