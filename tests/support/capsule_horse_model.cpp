#include "support/capsule_horse_model.h"

#include <cmath>
#include <string>
#include <vector>

#include "varen/tools/geometry/capsule_mesh.h"

namespace varen::testing {
namespace {

struct JointSpec {
  const char* name;
  const char* parent;  // "" for the root.
  Eigen::Vector3d position;
  double radius;  // Of the bone from the parent to this joint.
  bool has_tip;   // A leaf bone to `tip`, following this joint.
  Eigen::Vector3d tip;
  double tip_radius;
};

const std::vector<JointSpec>& joint_specs() {
  static const std::vector<JointSpec> specs = [] {
    std::vector<JointSpec> s = {
        {"Pelvis", "", {-0.56, 1.28, 0}, 0.0, true, {-0.8, 1.24, 0}, 0.25},
        {"Spine", "Pelvis", {-0.36, 1.38, 0}, 0.27, false, {}, 0},
        {"Spine1", "Spine", {-0.02, 1.38, 0}, 0.28, false, {}, 0},
        {"Spine2", "Spine1", {0.3, 1.38, 0}, 0.28, false, {}, 0},
        {"LScapula", "Spine2", {0.38, 1.46, -0.11}, 0.1, false, {}, 0},
        {"RScapula", "Spine2", {0.38, 1.46, 0.11}, 0.1, false, {}, 0},
        {"LFLeg1", "LScapula", {0.74, 1.1, -0.17}, 0.1, false, {}, 0},
        {"LFLeg2", "LFLeg1", {0.56, 0.9, -0.18}, 0.08, false, {}, 0},
        {"LFLeg3", "LFLeg2", {0.57, 0.5, -0.16}, 0.06, false, {}, 0},
        {"LFLeg4", "LFLeg3", {0.57, 0.16, -0.16}, 0.045, false, {}, 0},
        {"LFToe", "LFLeg4", {0.64, 0.06, -0.16}, 0.045, true, {0.68, 0.05, -0.16}, 0.05},
        {"RFLeg1", "RScapula", {0.74, 1.1, 0.17}, 0.1, false, {}, 0},
        {"RFLeg2", "RFLeg1", {0.56, 0.9, 0.18}, 0.08, false, {}, 0},
        {"RFLeg3", "RFLeg2", {0.57, 0.5, 0.16}, 0.06, false, {}, 0},
        {"RFLeg4", "RFLeg3", {0.57, 0.16, 0.16}, 0.045, false, {}, 0},
        {"RFToe", "RFLeg4", {0.64, 0.06, 0.16}, 0.045, true, {0.68, 0.05, 0.16}, 0.05},
        {"LBLeg1", "Pelvis", {-0.5, 1.15, -0.2}, 0.12, false, {}, 0},
        {"LBLeg2", "LBLeg1", {-0.3, 0.88, -0.22}, 0.1, false, {}, 0},
        {"LBLeg3", "LBLeg2", {-0.61, 0.56, -0.16}, 0.065, false, {}, 0},
        {"LBLeg4", "LBLeg3", {-0.58, 0.17, -0.15}, 0.045, false, {}, 0},
        {"LBToe", "LBLeg4", {-0.51, 0.06, -0.15}, 0.045, true, {-0.47, 0.05, -0.15}, 0.05},
        {"RBLeg1", "Pelvis", {-0.5, 1.15, 0.2}, 0.12, false, {}, 0},
        {"RBLeg2", "RBLeg1", {-0.3, 0.88, 0.22}, 0.1, false, {}, 0},
        {"RBLeg3", "RBLeg2", {-0.61, 0.56, 0.16}, 0.065, false, {}, 0},
        {"RBLeg4", "RBLeg3", {-0.58, 0.17, 0.15}, 0.045, false, {}, 0},
        {"RBToe", "RBLeg4", {-0.51, 0.06, 0.15}, 0.045, true, {-0.47, 0.05, 0.15}, 0.05},
        {"Neck", "Spine2", {0.68, 1.24, 0}, 0.2, false, {}, 0},
        {"Neck1", "Neck", {0.84, 1.42, 0}, 0.15, false, {}, 0},
        {"Neck2", "Neck1", {0.96, 1.6, 0}, 0.12, false, {}, 0},
        {"Head", "Neck2", {1.06, 1.76, 0}, 0.1, true, {1.4, 1.36, 0}, 0.08},
        {"Tail1", "Pelvis", {-0.8, 1.46, 0}, 0.06, false, {}, 0},
        {"Tail2", "Tail1", {-0.92, 1.38, 0}, 0.05, false, {}, 0},
        {"Tail3", "Tail2", {-0.99, 1.22, 0}, 0.045, false, {}, 0},
        {"Tail4", "Tail3", {-1.03, 1.04, 0}, 0.04, false, {}, 0},
        {"Tail5", "Tail4", {-1.05, 0.86, 0}, 0.035, true, {-1.06, 0.64, 0}, 0.03},
        {"Mouth", "Head", {1.05, 1.63, 0}, 0.07, true, {1.34, 1.27, 0}, 0.06},
        {"LEar", "Head", {1.04, 1.82, -0.055}, 0.025, true, {1.03, 1.98, -0.085}, 0.015},
        {"REar", "Head", {1.04, 1.82, 0.055}, 0.025, true, {1.03, 1.98, 0.085}, 0.015},
    };
    return s;
  }();
  return specs;
}

// The ring of `mesh` vertices at distance `radius` from `center` in the plane through it normal to `axis`.
std::vector<int> ring_at(const model::TriangleMesh& mesh, int offset, const Eigen::Vector3d& center,
                         const Eigen::Vector3d& axis, double radius) {
  std::vector<int> ring;
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
    const Eigen::Vector3d d = mesh.vertices.row(v).transpose() - center;
    if (std::abs(d.dot(axis)) < 1e-9 && std::abs(d.norm() - radius) < 1e-9)
      ring.push_back(offset + static_cast<int>(v));
  }
  return ring;
}

}  // namespace

model::BodyModel make_capsule_horse_model(int segments) {
  const auto& specs = joint_specs();
  const int J = static_cast<int>(specs.size());
  model::BodyModel model;
  model.name = "capsule-horse";
  for (const JointSpec& spec : specs) model.joint_names.push_back(spec.name);
  for (const JointSpec& spec : specs) {
    int parent = -1;
    for (int j = 0; j < J; ++j) {
      if (std::string(spec.parent) == specs[j].name) parent = j;
    }
    model.parents.push_back(parent);
  }
  std::vector<model::TriangleMesh> pieces;
  std::vector<int> owner;  // Joint that each piece follows.
  std::vector<std::vector<int>> regressor_rings(J);
  int offset = 0;
  auto add_piece = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int joint) {
    pieces.push_back(tools::capsule_mesh({a, b, radius}, segments, std::max(3, segments / 4)));
    owner.push_back(joint);
    const int first = offset;
    offset += static_cast<int>(pieces.back().vertices.rows());
    return first;
  };
  for (int j = 0; j < J; ++j) {
    const JointSpec& spec = specs[j];
    const int parent = model.parents[j];
    if (parent >= 0) {
      const Eigen::Vector3d a = specs[parent].position, b = spec.position;
      const int first = add_piece(a, b, spec.radius, parent);
      regressor_rings[j] = ring_at(pieces.back(), first, b, (b - a).normalized(), spec.radius);
    }
    if (spec.has_tip) {
      const Eigen::Vector3d a = spec.position, b = spec.tip;
      const int first = add_piece(a, b, spec.tip_radius, j);
      if (parent < 0) regressor_rings[j] = ring_at(pieces.back(), first, a, (b - a).normalized(), spec.tip_radius);
    }
  }
  const model::TriangleMesh mesh = tools::concatenate_meshes(pieces);
  const int V = static_cast<int>(mesh.vertices.rows());
  model.v_template = mesh.vertices;
  model.faces = mesh.faces;
  model.low_res_vertex_count = V;
  model.faces_low.resize(0, 3);

  std::vector<Eigen::Triplet<double>> weights;
  int v = 0;
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    for (Eigen::Index i = 0; i < pieces[p].vertices.rows(); ++i, ++v) {
      weights.emplace_back(v, owner[p], 1.0);
      model.parts[model.joint_names[owner[p]]].push_back(v);
    }
  }
  model.lbs_weights.resize(V, J);
  model.lbs_weights.setFromTriplets(weights.begin(), weights.end());
  std::vector<Eigen::Triplet<double>> regressor;
  for (int j = 0; j < J; ++j) {
    for (int r : regressor_rings[j]) regressor.emplace_back(j, r, 1.0 / regressor_rings[j].size());
  }
  model.J_regressor.resize(J, V);
  model.J_regressor.setFromTriplets(regressor.begin(), regressor.end());

  // Smooth shape directions (metres per unit beta): overall size, length, girth, leg length.
  model.shapedirs = Eigen::MatrixXd::Zero(3 * V, 4);
  for (int i = 0; i < V; ++i) {
    const Eigen::Vector3d p = model.v_template.row(i).transpose();
    model.shapedirs.block<3, 1>(3 * i, 0) = 0.03 * p;
    model.shapedirs(3 * i + 0, 1) = 0.04 * p.x();
    model.shapedirs.block<3, 1>(3 * i, 2) = 0.03 * Eigen::Vector3d(0.0, p.y() - 1.3, p.z()) * (p.y() > 0.9 ? 1.0 : 0.0);
    model.shapedirs(3 * i + 1, 3) = 0.03 * std::max(0.0, 1.0 - p.y());
  }
  model.posedirs.resize(3 * V, 0);

  auto extreme = [&](const std::string& part, const Eigen::Vector3d& direction) {
    int best = model.parts.at(part).front();
    for (int id : model.parts.at(part)) {
      if (model.v_template.row(id).dot(direction) > model.v_template.row(best).dot(direction)) best = id;
    }
    return best;
  };
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitY(), up = Eigen::Vector3d::UnitY();
  model.landmarks = {{"lfront_foot_tip", extreme("LFToe", down)}, {"rfront_foot_tip", extreme("RFToe", down)},
                     {"lback_foot_tip", extreme("LBToe", down)},  {"rback_foot_tip", extreme("RBToe", down)},
                     {"lear_tip", extreme("LEar", up)},           {"rear_tip", extreme("REar", up)},
                     {"tail_tip", extreme("Tail5", down)}};
  model.validate("capsule-horse");
  return model;
}

}  // namespace varen::testing
