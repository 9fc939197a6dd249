#include "varen/registration/mesh_checks.h"

#include <Eigen/Geometry>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <memory>
#include <mutex>

#include "varen/model/error.h"

namespace varen::registration {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

Eigen::Vector3d face_normal(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& faces, Eigen::Index f) {
  const Eigen::Vector3d a = v.row(faces(f, 0)), b = v.row(faces(f, 1)), c = v.row(faces(f, 2));
  return (b - a).cross(c - a);
}

// The CGAL mesh of a connectivity, its points not set. Checking that the faces form a polygon
// mesh and converting them is most of the cost of one self-intersection query, and the queries
// of a run are about one model's faces: the last connectivity is kept for the next query.
std::shared_ptr<const Mesh> mesh_of_connectivity(const Eigen::MatrixX3i& faces, Eigen::Index vertex_count) {
  static std::mutex mutex;
  static std::shared_ptr<const Mesh> last_mesh;
  static Eigen::MatrixX3i last_faces;
  const std::lock_guard<std::mutex> lock(mutex);
  if (last_mesh && static_cast<Eigen::Index>(last_mesh->number_of_vertices()) == vertex_count &&
      last_faces.rows() == faces.rows() && last_faces == faces)
    return last_mesh;
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(static_cast<size_t>(faces.rows()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    polygons.push_back({static_cast<std::size_t>(faces(f, 0)), static_cast<std::size_t>(faces(f, 1)),
                        static_cast<std::size_t>(faces(f, 2))});
  if (!CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons))
    throw Error("self-intersection check: the faces do not form a manifold polygon mesh");
  auto mesh = std::make_shared<Mesh>();
  const std::vector<Kernel::Point_3> points(static_cast<size_t>(vertex_count), Kernel::Point_3(0, 0, 0));
  // Adds vertices and faces in input order: vertex index v is input vertex v and face index i
  // input face i, so the caller sets points and reads face pairs by index.
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, *mesh);
  last_mesh = std::move(mesh);
  last_faces = faces;
  return last_mesh;
}

}  // namespace

int count_flipped_faces(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3d& deformed,
                        const Eigen::MatrixX3i& faces) {
  int flipped = 0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d before = face_normal(reference, faces, f), after = face_normal(deformed, faces, f);
    if (!(before.dot(after) > 0.0)) ++flipped;
  }
  return flipped;
}

std::vector<std::pair<int, int>> self_intersecting_face_pairs(const Eigen::MatrixX3d& vertices,
                                                              const Eigen::MatrixX3i& faces) {
  Mesh mesh = *mesh_of_connectivity(faces, vertices.rows());
  for (Eigen::Index v = 0; v < vertices.rows(); ++v)
    mesh.point(Mesh::Vertex_index(static_cast<Mesh::size_type>(v))) =
        Kernel::Point_3(vertices(v, 0), vertices(v, 1), vertices(v, 2));
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> found;
  CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(found));
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(found.size());
  for (const auto& [f, g] : found) {
    const int a = static_cast<int>(f.idx()), b = static_cast<int>(g.idx());
    pairs.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

DeformationCheck check_deformation(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3d& deformed,
                                   const Eigen::MatrixX3i& faces) {
  DeformationCheck check;
  check.flipped_faces = count_flipped_faces(reference, deformed, faces);
  std::vector<std::pair<int, int>> before, after;
  try {
    before = self_intersecting_face_pairs(reference, faces);
    after = self_intersecting_face_pairs(deformed, faces);
  } catch (const Error&) {
    check.reference_self_intersections = check.new_self_intersections = -1;
    return check;
  }
  std::vector<std::pair<int, int>> added;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(added));
  check.reference_self_intersections = static_cast<int>(before.size());
  check.new_self_intersections = static_cast<int>(added.size());
  return check;
}

}  // namespace varen::registration
