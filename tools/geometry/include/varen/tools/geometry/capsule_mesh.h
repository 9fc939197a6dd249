#pragma once
// Closed triangle meshes of capsules (a segment swept by a sphere) and open tubes along a
// polyline: the simulated handler is built from capsules, the lead rope is a tube.

#include <Eigen/Core>
#include <vector>

#include "varen/model/mesh.h"

namespace varen::tools {

struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // Segment end points, world frame (metres).
  Eigen::Vector3d b = Eigen::Vector3d::UnitY();
  double radius = 0.1;  // Metres.

  // Distance from `point` to the capsule's surface (negative inside).
  double signed_distance(const Eigen::Vector3d& point) const;
};

// A closed, outward-oriented mesh of `capsule`: `segments` vertices around, `cap_rings` rings
// per hemisphere. The chord error is radius * (1 - cos(pi / segments)). Throws varen::Error on a
// non-positive radius or segments < 3, cap_rings < 1.
model::TriangleMesh capsule_mesh(const Capsule& capsule, int segments = 20, int cap_rings = 5);

// An open tube of `radius` around `polyline` (at least two points), `sides` vertices around,
// with frames transported along the curve so it does not twist. Throws varen::Error on fewer
// than two points, a non-positive radius or sides < 3.
model::TriangleMesh tube_mesh(const std::vector<Eigen::Vector3d>& polyline, double radius, int sides = 8);

// Concatenates meshes (faces re-indexed).
model::TriangleMesh concatenate_meshes(const std::vector<model::TriangleMesh>& meshes);

}  // namespace varen::tools
