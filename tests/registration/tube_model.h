#pragma once
// A small smooth body model for registration tests: a closed tube along x with an asymmetric
// cross-section (so twists and slides along it are observable), a 5-joint tree (a tail behind
// the root, a spine-neck-head chain in front), 3 betas (girth, length, a bulge) and landmarks.
// Unlike the random test models its surface is a real one, so closest points and fits behave
// like they do on a horse.

#include <cmath>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::testing {

inline model::BodyModel make_tube_model(int rings = 30, int around = 20) {
  model::BodyModel m;
  m.name = "tube";
  m.joint_names = {"Pelvis", "Tail1", "Spine", "Neck", "Head"};
  m.parents = {-1, 0, 0, 2, 3};
  const std::vector<double> joint_x = {0.0, -0.35, 0.3, 0.6, 0.9};
  const double x0 = -0.5, x1 = 1.05;
  const int V = rings * around + 2;
  m.v_template.resize(V, 3);
  m.shapedirs = Eigen::MatrixXd::Zero(3 * V, 3);
  auto set_vertex = [&](int v, double x, double y, double z) {
    m.v_template.row(v) << x, y, z;
    m.shapedirs.block(3 * v, 0, 3, 1) << 0.0, 0.15 * y, 0.15 * z;  // Girth.
    m.shapedirs.block(3 * v, 1, 3, 1) << 0.05 * x, 0.0, 0.0;       // Length.
    m.shapedirs(3 * v + 1, 2) = 0.03 * std::sin(3.0 * x);          // Bulge.
  };
  for (int k = 0; k < rings; ++k) {
    const double x = x0 + (x1 - x0) * (k + 0.5) / rings;
    const double radius = 0.12 + 0.05 * std::sin(5.0 * x);
    for (int i = 0; i < around; ++i) {
      const double theta = 2.0 * M_PI * i / around;
      const double r = radius * (1.0 + 0.3 * std::cos(theta) + 0.12 * std::sin(2.0 * theta));
      set_vertex(k * around + i, x, r * std::cos(theta), r * std::sin(theta));
    }
  }
  const int back = V - 2, front = V - 1;
  set_vertex(back, x0, 0.0, 0.0);
  set_vertex(front, x1, 0.0, 0.0);
  std::vector<Eigen::Vector3i> faces;
  for (int k = 0; k + 1 < rings; ++k)
    for (int i = 0; i < around; ++i) {
      const int a = k * around + i, b = k * around + (i + 1) % around;
      const int c = a + around, d = b + around;
      faces.emplace_back(a, b, d);
      faces.emplace_back(a, d, c);
    }
  for (int i = 0; i < around; ++i) {
    faces.emplace_back(back, (i + 1) % around, i);
    const int last = (rings - 1) * around;
    faces.emplace_back(front, last + i, last + (i + 1) % around);
  }
  m.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) m.faces.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  m.low_res_vertex_count = V;

  // Hat-function skinning between the two joints bracketing a vertex along x.
  std::vector<int> order = {1, 0, 2, 3, 4};  // Joints sorted by x.
  std::vector<Eigen::Triplet<double>> weights;
  for (int v = 0; v < V; ++v) {
    const double x = m.v_template(v, 0);
    if (x <= joint_x[1]) {
      weights.emplace_back(v, 1, 1.0);
      continue;
    }
    if (x >= joint_x[4]) {
      weights.emplace_back(v, 4, 1.0);
      continue;
    }
    for (size_t s = 0; s + 1 < order.size(); ++s) {
      const int a = order[s], b = order[s + 1];
      if (x >= joint_x[a] && x <= joint_x[b]) {
        const double t = (x - joint_x[a]) / (joint_x[b] - joint_x[a]);
        weights.emplace_back(v, a, 1.0 - t);
        if (t > 0.0) weights.emplace_back(v, b, t);
        break;
      }
    }
  }
  m.lbs_weights.resize(V, 5);
  m.lbs_weights.setFromTriplets(weights.begin(), weights.end());
  // Each joint is the centroid of the ring nearest to it.
  std::vector<Eigen::Triplet<double>> regressor;
  for (int j = 0; j < 5; ++j) {
    const int k = std::min(rings - 1, std::max(0, static_cast<int>(std::floor((joint_x[j] - x0) / (x1 - x0) * rings))));
    for (int i = 0; i < around; ++i) regressor.emplace_back(j, k * around + i, 1.0 / around);
  }
  m.J_regressor.resize(5, V);
  m.J_regressor.setFromTriplets(regressor.begin(), regressor.end());
  const int mid = rings / 2;
  m.landmarks = {{"tail_tip", back},
                 {"nose", front},
                 {"withers", mid * around + around / 4},
                 {"belly", mid * around + 3 * around / 4},
                 {"left_flank", (rings / 4) * around}};
  m.validate("tube model");
  return m;
}

}  // namespace varen::testing
