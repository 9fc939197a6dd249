#include "varen/tools/builder/horse_rig.h"

#include <algorithm>
#include <limits>

#include "varen/model/error.h"
#include "varen/model/stopwatch.h"
#include "varen/tools/builder/bone_heat_weights.h"
#include "varen/tools/builder/horse_recipe.h"
#include "varen/tools/builder/implicit_body.h"
#include "varen/tools/builder/implicit_surface_mesher.h"
#include "varen/tools/builder/joint_regressor_fit.h"
#include "varen/tools/geometry/midpoint_subdivision.h"

namespace varen::tools {
namespace {

// Dominant joint of every vertex.
std::vector<int> dominant_joints(const model::SparseRowMatrix& weights) {
  std::vector<int> dominant(weights.rows(), 0);
  for (int v = 0; v < weights.outerSize(); ++v) {
    double best = -1.0;
    for (model::SparseRowMatrix::InnerIterator it(weights, v); it; ++it)
      if (it.value() > best) {
        best = it.value();
        dominant[v] = static_cast<int>(it.col());
      }
  }
  return dominant;
}

int pick_landmark(const RecipeLandmark& rule, const model::BodyModel& model, const std::vector<int>& dominant,
                  const HorseRecipe& recipe, const std::string& source) {
  const int part = rule.part.empty() ? -1 : recipe.joint_index(rule.part);
  int best = -1;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int v = 0; v < model.low_res_vertex_count; ++v) {
    if (part >= 0 && dominant[v] != part) continue;
    const Eigen::Vector3d p = model.v_template.row(v);
    const double score = rule.use_extreme ? p.dot(rule.point) : -(p - rule.point).squaredNorm();
    if (score > best_score) {
      best_score = score;
      best = v;
    }
  }
  if (best < 0)
    throw key_error(source, "landmarks." + rule.name, "part '" + rule.part + "' has no low-resolution vertex");
  return best;
}

// The mesher clips the surface by its bounding sphere, so the sphere must contain every primitive
// with room to spare, and its centre must be inside the body: the centre of the primitives'
// bounding box when it is inside, else the joint closest to it.
void place_bounding_sphere(const ImplicitBody& body, const HorseRecipe& recipe, SurfaceMeshingOptions& meshing) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& primitive : body.primitives()) {
    const double reach = primitive.is_ellipsoid ? primitive.radii.maxCoeff() : 0.0;
    double section_reach = 0.0;
    for (const auto& section : primitive.sections) section_reach = std::max({section_reach, section.y(), section.z()});
    const double r = std::max({reach, section_reach, primitive.cap_start, primitive.cap_end});
    for (const Eigen::Vector3d& end : {primitive.from, primitive.is_ellipsoid ? primitive.from : primitive.to}) {
      lo = lo.cwiseMin(end - Eigen::Vector3d::Constant(r));
      hi = hi.cwiseMax(end + Eigen::Vector3d::Constant(r));
    }
  }
  Eigen::Vector3d center = 0.5 * (lo + hi);
  if (body.value(center) >= 0.0) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& joint : recipe.joints)
      if (body.value(joint.position) < 0.0 && (joint.position - center).norm() < best) {
        best = (joint.position - center).norm();
        center = joint.position;
      }
  }
  meshing.bounding_center = center;
  meshing.bounding_radius = 1.1 * std::max((hi - center).norm(), (lo - center).norm());
}

}  // namespace

model::BodyModel build_horse_rig(const nlohmann::json& recipe_json, HorseRigReport* report, const std::string& source) {
  const HorseRecipe recipe = parse_horse_recipe(recipe_json, source);
  HorseRigReport local_report;
  HorseRigReport& out = report ? *report : local_report;
  const int J = static_cast<int>(recipe.joints.size());

  model::Stopwatch step;
  const ImplicitBody body(recipe.primitives, recipe.ground_blend);
  SurfaceMeshingOptions meshing;
  place_bounding_sphere(body, recipe, meshing);
  meshing.angle_deg = recipe.mesh.mesher_angle_deg;
  meshing.radius = recipe.mesh.mesher_radius;
  meshing.distance = recipe.mesh.mesher_distance;
  meshing.target_vertices = recipe.mesh.low_res_vertices;
  meshing.remesh_iterations = recipe.mesh.remesh_iterations;
  meshing.projection_iterations = recipe.mesh.projection_iterations;
  const MeshedSurface low = mesh_implicit_surface(body, meshing);
  Subdivision full = subdivide_midpoints(low.vertices, low.faces);
  const Eigen::Index V_low = low.vertices.rows();
  // The midpoint of an edge across a thin part (an ear's rim) can be projected onto the part's far
  // side, folding the skin; a move is held to a quarter of the edge's length (on the default horse
  // a few dozen midpoints, at the ears, hocks and hooves, would move farther).
  for (Eigen::Index v = V_low; v < full.vertices.rows(); ++v) {
    const Eigen::Vector3d midpoint = full.vertices.row(v).transpose();
    const Eigen::Vector3d projected = body.project(midpoint, recipe.mesh.projection_iterations);
    const double edge =
        (low.vertices.row(full.edge_endpoints(v - V_low, 0)) - low.vertices.row(full.edge_endpoints(v - V_low, 1)))
            .norm();
    const double move = (projected - midpoint).norm();
    const double limit = 0.25 * edge;
    full.vertices.row(v) = (move > limit ? midpoint + (limit / move) * (projected - midpoint) : projected).transpose();
  }
  out.seconds_meshing = step.seconds();

  model::BodyModel model;
  model.name = recipe.name;
  model.v_template = full.vertices;
  model.faces = full.faces;
  model.faces_low = low.faces;
  model.low_res_vertex_count = static_cast<int>(V_low);
  const Eigen::Index V = model.v_template.rows();
  model.shapedirs.resize(3 * V, 0);
  model.posedirs.resize(3 * V, 0);
  for (const auto& joint : recipe.joints) {
    model.joint_names.push_back(joint.name);
    model.parents.push_back(joint.parent);
  }

  step = model::Stopwatch();
  std::vector<BoneSegment> bones;
  for (const auto& joint : recipe.joints) bones.push_back({joint.position, joint.bone_end, joint.skin_reach});
  BoneHeatOptions heat;
  heat.max_influences = recipe.skinning.max_influences;
  heat.heat_constant = recipe.skinning.heat_constant;
  model.lbs_weights = bone_heat_weights(model.v_template, model.faces, bones, heat);
  const std::vector<int> dominant = dominant_joints(model.lbs_weights);
  for (int j = 0; j < J; ++j) model.parts[recipe.joints[j].name];
  for (Eigen::Index v = 0; v < V; ++v) model.parts[recipe.joints[dominant[v]].name].push_back(static_cast<int>(v));
  out.seconds_skinning = step.seconds();

  step = model::Stopwatch();
  Eigen::MatrixX3d joints(J, 3), axes(J, 3);
  for (int j = 0; j < J; ++j) {
    joints.row(j) = recipe.joints[j].position.transpose();
    axes.row(j) = (recipe.joints[j].bone_end - recipe.joints[j].position).normalized().transpose();
  }
  JointRegressorOptions regressor;
  regressor.slab_half_width = recipe.regressor.slab_half_width;
  regressor.max_radius = recipe.regressor.max_radius;
  regressor.max_error = recipe.regressor.max_error;
  model.J_regressor =
      fit_joint_regressor(low.vertices, static_cast<int>(V), joints, axes, model.joint_names, regressor);
  const Eigen::MatrixX3d regressed = model.J_regressor * model.v_template;
  out.max_regressor_error = (regressed - joints).rowwise().norm().maxCoeff();
  out.seconds_regressor = step.seconds();

  for (const auto& rule : recipe.landmarks)
    model.landmarks[rule.name] = pick_landmark(rule, model, dominant, recipe, source);

  out.mesher_vertices = low.mesher_vertices;
  out.edge_length = low.edge_length;
  out.low_res_vertices = static_cast<int>(V_low);
  out.full_res_vertices = static_cast<int>(V);
  out.lowest_vertex = model.v_template.col(1).minCoeff();
  if (model.landmarks.count("withers")) out.withers_height = model.v_template(model.landmarks.at("withers"), 1);
  if (model.landmarks.count("lshoulder_point") && model.landmarks.count("lbuttock_point"))
    out.body_length = model.v_template(model.landmarks.at("lshoulder_point"), 0) -
                      model.v_template(model.landmarks.at("lbuttock_point"), 0);
  return model;
}

}  // namespace varen::tools
