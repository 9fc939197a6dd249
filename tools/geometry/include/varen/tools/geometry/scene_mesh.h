#pragma once
// The triangle soup the capture simulator shoots rays at: every surface of one frame (horse,
// floor, handler, rope) in one mesh, each face tagged with what it is.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace varen::tools {

// What a scan point is, as the per-point label file stores it (docs/FORMATS.md, "Meshes and
// scans"). The values are part of the file format: never renumber them.
enum class PointLabel : std::uint8_t {
  Horse = 0,
  Floor = 1,
  Handler = 2,
  Rope = 3,
  Outlier = 4,
};
constexpr int kNumPointLabels = 5;

// "horse", "floor", "handler", "rope", "outlier".
const char* point_label_name(PointLabel label);

// A rectangle of the floor plane. Rays meet it analytically: as two huge triangles in the AABB
// tree it would double the cost of every ray that hits the floor.
struct FloorPatch {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   // World frame, metres.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // Unit, pointing up (into the room).
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();  // Unit, in the plane; v = normal x u.
  double half_u = 2.0;                                // Half extents along u and v (metres).
  double half_v = 1.5;

  Eigen::Vector3d v_axis() const { return normal.cross(u_axis); }
  // Signed height of `point` above the plane (metres).
  double height(const Eigen::Vector3d& point) const { return normal.dot(point - center); }
};

// A triangle mesh in metres with one label per face and, for horse faces, the index of the face
// in the horse mesh it came from (-1 for every other surface), so a hit can be traced back to
// the horse's parts.
struct SceneMesh {
  Eigen::MatrixX3d vertices;                              // V x 3, metres.
  Eigen::MatrixX3i faces;                                 // F x 3 indices into vertices.
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> labels;  // F PointLabel values.
  Eigen::VectorXi source_faces;                           // F: face index in the horse mesh, or -1.
  std::optional<FloorPatch> floor;                        // Label Floor; not part of the faces.

  Eigen::Index num_faces() const { return faces.rows(); }
};

// Appends a mesh (V x 3 vertices, F x 3 faces) whose faces all carry `label`. Horse faces keep
// their own index as source face; other labels get -1. Throws varen::Error when a face index is
// outside [0, V).
void append_to_scene(SceneMesh& scene, const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                     PointLabel label);

}  // namespace varen::tools
