#include "varen/tools/builder/horse_prototypes.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "varen/model/io/json_fields.h"
#include "varen/tools/builder/bone_scaling.h"

namespace varen::tools {
namespace {

using namespace model::json_fields;

const std::string kKey = "shape_variation";

// Uniform in [low, high] from the raw 32-bit output, so the sequence does not depend on the
// standard library's distribution implementation.
double uniform(std::mt19937& random, double low, double high) {
  return low + (high - low) * (static_cast<double>(random()) / 4294967296.0);
}

// J x 3 relative scale changes per unit of a factor.
Eigen::MatrixX3d parse_effects(const nlohmann::json& effects, const model::BodyModel& rig, const std::string& path,
                               const std::string& source) {
  if (!effects.is_object()) throw key_error(source, path, "expected an object {joint: [along, depth, width]}");
  Eigen::MatrixX3d out = Eigen::MatrixX3d::Zero(rig.num_joints(), 3);
  for (auto it = effects.begin(); it != effects.end(); ++it) {
    const std::string key = join(path, it.key());
    const std::vector<int> joints = joints_named(rig.joint_names, it.key());
    if (joints.empty()) throw key_error(source, key, "not a joint of the rig (nor a side-less name of a pair of joints)");
    const Eigen::VectorXd effect = numbers(it.value(), 3, key, source);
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

HorsePrototypes generate_horse_prototypes(const model::BodyModel& rig, const nlohmann::json& variation,
                                          const std::string& source) {
  const int J = rig.num_joints();
  const std::uint32_t seed = static_cast<std::uint32_t>(integer(member(variation, "seed", kKey, source), join(kKey, "seed"), source));
  const std::string height_landmark = text(member(variation, "height_landmark", kKey, source), join(kKey, "height_landmark"), source);
  int height_vertex = -1;
  try {
    height_vertex = rig.landmark_vertex(height_landmark);
  } catch (const Error& error) {
    throw key_error(source, join(kKey, "height_landmark"), error.what());
  }
  std::vector<int> legs;
  for (const std::string& name : texts(member(variation, "standing_legs", kKey, source), join(kKey, "standing_legs"), source)) {
    try {
      legs.push_back(rig.joint_index(name));
    } catch (const Error& error) {
      throw key_error(source, join(kKey, "standing_legs"), error.what());
    }
  }
  const Eigen::MatrixX3d build_effects =
      parse_effects(member(variation, "build_effects", kKey, source), rig, join(kKey, "build_effects"), source);
  std::vector<Eigen::MatrixX3d> factor_effects;
  HorsePrototypes result;
  result.factor_names = {"size", "build"};
  const nlohmann::json& factors = array(member(variation, "factors", kKey, source), join(kKey, "factors"), source);
  for (size_t f = 0; f < factors.size(); ++f) {
    const std::string path = join(kKey, "factors") + "[" + std::to_string(f) + "]";
    result.factor_names.push_back(text(member(factors[f], "name", path, source), join(path, "name"), source));
    factor_effects.push_back(parse_effects(member(factors[f], "effects", path, source), rig, join(path, "effects"), source));
  }

  // Sample heights and builds per breed, then the independent factors, all from one stream.
  std::mt19937 random(seed);
  std::vector<double> heights, builds;
  const nlohmann::json& breeds = array(member(variation, "breeds", kKey, source), join(kKey, "breeds"), source);
  if (breeds.empty()) throw key_error(source, join(kKey, "breeds"), "expected at least one breed");
  for (size_t b = 0; b < breeds.size(); ++b) {
    const std::string path = join(kKey, "breeds") + "[" + std::to_string(b) + "]";
    const std::string name = text(member(breeds[b], "name", path, source), join(path, "name"), source);
    const int count = integer(member(breeds[b], "count", path, source), join(path, "count"), source);
    if (count < 0) throw key_error(source, join(path, "count"), "expected a non-negative integer");
    const Eigen::VectorXd height = numbers(member(breeds[b], "withers_height", path, source), 2, join(path, "withers_height"), source);
    const Eigen::VectorXd build = numbers(member(breeds[b], "build", path, source), 2, join(path, "build"), source);
    if (!(height(0) > 0.0 && height(1) >= height(0))) {
      throw key_error(source, join(path, "withers_height"), "expected [min, max] with 0 < min <= max (metres)");
    }
    for (int n = 0; n < count; ++n) {
      heights.push_back(uniform(random, height(0), height(1)));
      builds.push_back(uniform(random, build(0), build(1)));
      result.breeds.push_back(name);
    }
  }
  const int N = static_cast<int>(heights.size());
  if (N < 2) throw key_error(source, join(kKey, "breeds"), "expected at least 2 horses in all");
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
      throw key_error(source, kKey, "effects shrink a part below 20% of its size; reduce build_effects or factors");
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
