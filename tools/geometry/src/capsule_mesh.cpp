#include "varen/tools/geometry/capsule_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "varen/model/error.h"
#include "varen/model/math_constants.h"

namespace varen::tools {
namespace {

using model::kPi;

// Any unit vector perpendicular to `axis` (unit).
Eigen::Vector3d perpendicular(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d helper = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return axis.cross(helper).normalized();
}

// Quads between consecutive rings of `sides` vertices, starting at vertex `first`, as triangles.
void stitch_rings(std::vector<Eigen::Vector3i>& faces, int first, int rings, int sides) {
  for (int r = 0; r + 1 < rings; ++r) {
    for (int s = 0; s < sides; ++s) {
      const int a = first + r * sides + s;
      const int b = first + r * sides + (s + 1) % sides;
      const int c = a + sides;
      const int d = b + sides;
      faces.emplace_back(a, b, d);
      faces.emplace_back(a, d, c);
    }
  }
}

model::TriangleMesh to_mesh(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& faces) {
  model::TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i) mesh.vertices.row(static_cast<Eigen::Index>(i)) = vertices[i];
  mesh.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) mesh.faces.row(static_cast<Eigen::Index>(i)) = faces[i];
  return mesh;
}

}  // namespace

double Capsule::signed_distance(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d axis = b - a;
  const double length2 = axis.squaredNorm();
  const double t = length2 > 0 ? std::clamp((point - a).dot(axis) / length2, 0.0, 1.0) : 0.0;
  return (point - (a + t * axis)).norm() - radius;
}

model::TriangleMesh capsule_mesh(const Capsule& capsule, int segments, int cap_rings) {
  if (!(capsule.radius > 0) || segments < 3 || cap_rings < 1) {
    throw Error("capsule mesh: need radius > 0, segments >= 3 and cap_rings >= 1");
  }
  const Eigen::Vector3d axis_vector = capsule.b - capsule.a;
  const Eigen::Vector3d axis =
      axis_vector.norm() > 0 ? Eigen::Vector3d(axis_vector.normalized()) : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = perpendicular(axis);
  const Eigen::Vector3d v = axis.cross(u);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  // Rings from the pole below a, over the cylinder, to the pole above b; the poles are single
  // vertices. The cylinder gets rings about as far apart as the vertices around it, so its
  // triangles stay compact (long slivers make every ray near them visit many AABB nodes).
  const double length = axis_vector.norm();
  const int cylinder_steps = std::max(1, static_cast<int>(std::ceil(length / (2.0 * kPi * capsule.radius / segments))));
  vertices.push_back(capsule.a - capsule.radius * axis);
  auto add_ring = [&](const Eigen::Vector3d& center, double polar) {
    for (int s = 0; s < segments; ++s) {
      const double azimuth = 2.0 * kPi * s / segments;
      const Eigen::Vector3d radial = std::cos(azimuth) * u + std::sin(azimuth) * v;
      vertices.push_back(center + capsule.radius * (std::cos(polar) * radial + std::sin(polar) * axis));
    }
  };
  for (int k = 1; k <= cap_rings; ++k) add_ring(capsule.a, -0.5 * kPi + 0.5 * kPi * k / cap_rings);
  for (int k = 1; k < cylinder_steps; ++k)
    add_ring(capsule.a + (static_cast<double>(k) / cylinder_steps) * axis_vector, 0.0);
  for (int k = 0; k < cap_rings; ++k) add_ring(capsule.b, 0.5 * kPi * k / cap_rings);
  const int rings = 2 * cap_rings + cylinder_steps - 1;
  vertices.push_back(capsule.b + capsule.radius * axis);
  const int top = static_cast<int>(vertices.size()) - 1;
  for (int s = 0; s < segments; ++s) faces.emplace_back(0, 1 + (s + 1) % segments, 1 + s);
  stitch_rings(faces, 1, rings, segments);
  const int last_ring = 1 + (rings - 1) * segments;
  for (int s = 0; s < segments; ++s) faces.emplace_back(top, last_ring + s, last_ring + (s + 1) % segments);
  return to_mesh(vertices, faces);
}

model::TriangleMesh tube_mesh(const std::vector<Eigen::Vector3d>& polyline, double radius, int sides) {
  if (polyline.size() < 2 || !(radius > 0) || sides < 3) {
    throw Error("tube mesh: need at least two points, radius > 0 and sides >= 3");
  }
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  Eigen::Vector3d normal;
  for (std::size_t i = 0; i < polyline.size(); ++i) {
    const Eigen::Vector3d tangent =
        (polyline[std::min(i + 1, polyline.size() - 1)] - polyline[i > 0 ? i - 1 : 0]).normalized();
    // Parallel transport: remove the new tangent's component from the previous normal.
    normal = i == 0 ? perpendicular(tangent) : Eigen::Vector3d((normal - normal.dot(tangent) * tangent).normalized());
    const Eigen::Vector3d binormal = tangent.cross(normal);
    for (int s = 0; s < sides; ++s) {
      const double azimuth = 2.0 * kPi * s / sides;
      vertices.push_back(polyline[i] + radius * (std::cos(azimuth) * normal + std::sin(azimuth) * binormal));
    }
  }
  stitch_rings(faces, 0, static_cast<int>(polyline.size()), sides);
  return to_mesh(vertices, faces);
}

model::TriangleMesh concatenate_meshes(const std::vector<model::TriangleMesh>& meshes) {
  model::TriangleMesh result;
  Eigen::Index vertices = 0, faces = 0;
  for (const auto& mesh : meshes) {
    vertices += mesh.vertices.rows();
    faces += mesh.faces.rows();
  }
  result.vertices.resize(vertices, 3);
  result.faces.resize(faces, 3);
  Eigen::Index v = 0, f = 0;
  for (const auto& mesh : meshes) {
    result.vertices.middleRows(v, mesh.vertices.rows()) = mesh.vertices;
    result.faces.middleRows(f, mesh.faces.rows()) = mesh.faces.array() + static_cast<int>(v);
    v += mesh.vertices.rows();
    f += mesh.faces.rows();
  }
  return result;
}

}  // namespace varen::tools
