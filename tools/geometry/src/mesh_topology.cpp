#include "varen/tools/geometry/mesh_topology.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <vector>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

// Adds the faces one by one; false when one of them would make an edge non-manifold.
bool build_mesh(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, CgalMesh& mesh) {
  std::vector<CgalMesh::Vertex_index> handles;
  handles.reserve(vertices.rows());
  for (Eigen::Index v = 0; v < vertices.rows(); ++v)
    handles.push_back(mesh.add_vertex(Kernel::Point_3(vertices(v, 0), vertices(v, 1), vertices(v, 2))));
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const int a = faces(f, 0), b = faces(f, 1), c = faces(f, 2);
    if (a == b || b == c || c == a) return false;
    if (mesh.add_face(handles[a], handles[b], handles[c]) == CgalMesh::null_face()) return false;
  }
  return true;
}

}  // namespace

MeshTopology mesh_topology(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  MeshTopology topology;
  if (faces.rows() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= vertices.rows()))
    throw Error("mesh topology: face index outside [0, " + std::to_string(vertices.rows()) + ")");
  CgalMesh mesh;
  if (!build_mesh(vertices, faces, mesh)) return topology;
  int used = 0, pinched = 0;
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    ++used;
    if (PMP::is_non_manifold_vertex(v, mesh)) ++pinched;
  }
  topology.unreferenced_vertices = static_cast<int>(vertices.rows()) - used;
  topology.manifold = pinched == 0;
  topology.closed = CGAL::is_closed(mesh);
  auto component_map = mesh.add_property_map<CgalMesh::Face_index, std::size_t>("f:component", 0).first;
  topology.components = static_cast<int>(PMP::connected_components(mesh, component_map));
  topology.euler_characteristic =
      used - static_cast<int>(mesh.number_of_edges()) + static_cast<int>(mesh.number_of_faces());
  if (topology.manifold && topology.closed && topology.components == 1)
    topology.genus = (2 - topology.euler_characteristic) / 2;
  return topology;
}

bool mesh_self_intersects(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  CgalMesh mesh;
  if (!build_mesh(vertices, faces, mesh)) throw Error("self-intersection test: the mesh is not manifold");
  return PMP::does_self_intersect(mesh);
}

}  // namespace varen::tools
