#pragma once
// A horse made of capsules for the capture simulator's tests: its exact surface is the union of
// the capsules, so every scan point can be checked against analytic geometry rather than against
// the simulator's own bookkeeping. Model frame: x forward, y up, z right, hooves on y = 0.

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "varen/model/mesh.h"
#include "varen/tools/geometry/capsule_mesh.h"

namespace varen::testing {

struct CapsuleHorse {
  model::TriangleMesh mesh;
  std::map<std::string, std::vector<int>> parts;   // Part name -> vertex ids.
  std::map<std::string, tools::Capsule> capsules;  // The visible body parts.
  tools::Capsule organ;                            // A closed surface inside the body: no pod can see it.

  // Signed distance to the union of the visible capsules (negative inside the horse).
  double signed_distance(const Eigen::Vector3d& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& [name, capsule] : capsules) d = std::min(d, capsule.signed_distance(p));
    return d;
  }
};

// 48 segments around: the chord error is below 0.7 mm for the 0.32 m body.
constexpr int kCapsuleHorseSegments = 48;

inline CapsuleHorse make_capsule_horse() {
  CapsuleHorse horse;
  horse.capsules = {
      {"Spine", {{-0.5, 1.2, 0.0}, {0.5, 1.2, 0.0}, 0.32}},
      {"Neck", {{0.55, 1.3, 0.0}, {0.9, 1.65, 0.0}, 0.14}},
      {"Head", {{0.97, 1.72, 0.0}, {1.25, 1.35, 0.0}, 0.11}},
      {"LFLeg1", {{0.45, 0.07, -0.18}, {0.45, 1.0, -0.18}, 0.07}},
      {"RFLeg1", {{0.45, 0.07, 0.18}, {0.45, 1.0, 0.18}, 0.07}},
      {"LBLeg1", {{-0.45, 0.07, -0.18}, {-0.45, 1.0, -0.18}, 0.07}},
      {"RBLeg1", {{-0.45, 0.07, 0.18}, {-0.45, 1.0, 0.18}, 0.07}},
      {"Tail1", {{-0.8, 1.3, 0.0}, {-1.0, 0.8, 0.0}, 0.04}},
  };
  horse.organ = {{-0.1, 1.2, 0.0}, {0.1, 1.2, 0.0}, 0.1};
  std::vector<model::TriangleMesh> pieces;
  int offset = 0;
  for (const auto& [name, capsule] : horse.capsules) {
    pieces.push_back(tools::capsule_mesh(capsule, kCapsuleHorseSegments, 12));
    const int count = static_cast<int>(pieces.back().vertices.rows());
    for (int v = 0; v < count; ++v) horse.parts[name].push_back(offset + v);
    offset += count;
  }
  pieces.push_back(tools::capsule_mesh(horse.organ, kCapsuleHorseSegments, 12));
  horse.mesh = tools::concatenate_meshes(pieces);
  return horse;
}

}  // namespace varen::testing
