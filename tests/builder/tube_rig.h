#pragma once
// A rigged closed tube for tests of shape and muscle tools: a chain of joints along one axis,
// smooth linear-ramp skinning weights (full weight away from the joints), parts = dominant joint,
// and a regressor averaging the ring of vertices through each joint (which lies on the axis).

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <cmath>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::testing {

struct TubeRigSpec {
  std::vector<std::string> joint_names{"Root", "A", "B"};
  // Joint j sits at start + j * segment_length * axis; the tube ends one segment past the last joint.
  Eigen::Vector3d start{0.0, 0.0, 0.0};
  Eigen::Vector3d axis{1.0, 0.0, 0.0};
  double segment_length = 1.0;
  double radius = 0.2;
  int rings_per_segment = 20;
  int ring_vertices = 24;
  double blend_half_width = 0.2;  // Weights ramp linearly over +-this distance around each joint.
};

inline model::BodyModel make_tube_rig(const TubeRigSpec& spec = TubeRigSpec()) {
  const int J = static_cast<int>(spec.joint_names.size());
  const int rings = J * spec.rings_per_segment + 1;
  const int R = spec.ring_vertices;
  const Eigen::Vector3d axis = spec.axis.normalized();
  Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  model::BodyModel rig;
  rig.name = "tube";
  rig.joint_names = spec.joint_names;
  rig.parents.resize(J);
  for (int j = 0; j < J; ++j) rig.parents[j] = j - 1;
  const int V = rings * R + 2;
  rig.v_template.resize(V, 3);
  std::vector<double> along(V);
  const double length = J * spec.segment_length;
  for (int r = 0; r < rings; ++r) {
    const double s = length * r / (rings - 1);
    for (int k = 0; k < R; ++k) {
      const double angle = 2.0 * M_PI * k / R;
      rig.v_template.row(r * R + k) =
          (spec.start + s * axis + spec.radius * (std::cos(angle) * u + std::sin(angle) * w)).transpose();
      along[r * R + k] = s;
    }
  }
  rig.v_template.row(V - 2) = spec.start.transpose();
  along[V - 2] = 0.0;
  rig.v_template.row(V - 1) = (spec.start + length * axis).transpose();
  along[V - 1] = length;
  std::vector<Eigen::Vector3i> faces;
  for (int r = 0; r + 1 < rings; ++r) {
    for (int k = 0; k < R; ++k) {
      const int a = r * R + k, b = r * R + (k + 1) % R, c = (r + 1) * R + k, d = (r + 1) * R + (k + 1) % R;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  }
  for (int k = 0; k < R; ++k) {
    faces.push_back({V - 2, (k + 1) % R, k});
    faces.push_back({V - 1, (rings - 1) * R + k, (rings - 1) * R + (k + 1) % R});
  }
  rig.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) rig.faces.row(f) = faces[f].transpose();
  rig.faces_low.resize(0, 3);
  rig.low_res_vertex_count = V;
  rig.shapedirs = Eigen::MatrixXd::Zero(3 * V, 0);

  std::vector<Eigen::Triplet<double>> weights;
  for (int v = 0; v < V; ++v) {
    const double s = along[v];
    // Weight of the joint whose segment holds s, shared with the previous joint near its start.
    const int j = std::min(J - 1, static_cast<int>(std::floor(s / spec.segment_length)));
    const double from_joint = s - j * spec.segment_length;
    const double to_next = (j + 1) * spec.segment_length - s;
    double wj = 1.0, previous = 0.0, next = 0.0;
    if (j > 0 && from_joint < spec.blend_half_width) {
      wj = 0.5 + 0.5 * from_joint / spec.blend_half_width;
      previous = 1.0 - wj;
    } else if (j + 1 < J && to_next < spec.blend_half_width) {
      wj = 0.5 + 0.5 * to_next / spec.blend_half_width;
      next = 1.0 - wj;
    }
    weights.emplace_back(v, j, wj);
    if (previous > 0.0) weights.emplace_back(v, j - 1, previous);
    if (next > 0.0) weights.emplace_back(v, j + 1, next);
    rig.parts[spec.joint_names[wj >= 0.5 ? j : (previous > 0.0 ? j - 1 : j + 1)]].push_back(v);
  }
  rig.lbs_weights.resize(V, J);
  rig.lbs_weights.setFromTriplets(weights.begin(), weights.end());
  std::vector<Eigen::Triplet<double>> regressor;
  for (int j = 0; j < J; ++j) {
    const int ring = j * spec.rings_per_segment;
    for (int k = 0; k < R; ++k) regressor.emplace_back(j, ring * R + k, 1.0 / R);
  }
  rig.J_regressor.resize(J, V);
  rig.J_regressor.setFromTriplets(regressor.begin(), regressor.end());
  rig.validate("tube rig");
  return rig;
}

}  // namespace varen::testing
