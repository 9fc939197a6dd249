#pragma once
// Where a simulated handler stands and the lead rope is tied: the horse's head, its shoulders
// and the direction it faces, from the model's parts when the mesh is a model instance, or from
// the model frame's conventions (x forward, y up) for any other mesh.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/model/mesh.h"

namespace varen::tools {

// Part names (the model's, keyed by name so one config serves VAREN and the default horse).
struct HorseAnchorParts {
  std::vector<std::string> head = {"Head"};
  std::vector<std::string> left_shoulder = {"LScapula"};
  std::vector<std::string> right_shoulder = {"RScapula"};
};

struct HorseAnchors {
  std::vector<int> head;            // Vertex ids of the head.
  std::vector<int> left_shoulder;   // Vertex ids around the left shoulder.
  std::vector<int> right_shoulder;  // ... and the right one.
  Eigen::Vector3d forward;          // Unit, horizontal: from the body's centroid towards the head.
  Eigen::Vector3d right;            // Unit, horizontal: forward x up (the model frame's +z).
};

// `up` is the world's unit up direction. With `parts` (part name -> vertex ids, e.g.
// BodyModel::parts, valid for `horse`), the named parts are used; without, or when a named part
// is missing or empty, the head is the front 15% of the mesh along x and the shoulders the band
// 30-45% behind the front, split by the sign of z. Throws varen::Error on an empty mesh or a part
// vertex outside the mesh.
HorseAnchors find_horse_anchors(const model::TriangleMesh& horse, const Eigen::Vector3d& up,
                                const std::map<std::string, std::vector<int>>* parts = nullptr,
                                const HorseAnchorParts& names = {});

// Area-weighted unit vertex normals (V x 3); vertices on no face get (0, 0, 0).
Eigen::MatrixX3d vertex_normals(const model::TriangleMesh& mesh);

}  // namespace varen::tools
