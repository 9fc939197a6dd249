#include "varen/tools/builder/implicit_surface_mesher.h"

#include <CGAL/Complex_2_in_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_with_circumcenter_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Random.h>
#include <CGAL/Robust_circumcenter_traits_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_cell_base_3.h>
#include <CGAL/Surface_mesh_vertex_base_3.h>
#include <CGAL/make_surface_mesh.h>

#include <cmath>
#include <cstdlib>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

// Surface_mesher keeps its refinement queues in std::set / std::map keyed by vertex and cell
// handles, which compare by address unless the element carries a time stamp. By address, the
// mesh depended on the heap's history: the same body meshed differently after other work in the
// process (a test binary's earlier tests). With a time stamp (as Mesh_3's own bases have) handles
// compare in creation order and the mesh is a function of the body alone.
template <class Base>
class TimeStamped : public Base {
 public:
  using Base::Base;
  using Has_timestamp = CGAL::Tag_true;
  template <class Tds>
  struct Rebind_TDS {
    using Other = TimeStamped<typename Base::template Rebind_TDS<Tds>::Other>;
  };
  std::size_t time_stamp() const { return time_stamp_; }
  void set_time_stamp(const std::size_t& stamp) { time_stamp_ = stamp; }

 private:
  std::size_t time_stamp_ = std::size_t(-1);
};

// CGAL::Surface_mesh_default_triangulation_3 with time-stamped vertices and cells.
using Kernel = CGAL::Robust_circumcenter_traits_3<CGAL::Exact_predicates_inexact_constructions_kernel>;
using VertexBase = TimeStamped<CGAL::Surface_mesh_vertex_base_3<Kernel>>;
using CellBase = TimeStamped<
    CGAL::Delaunay_triangulation_cell_base_with_circumcenter_3<Kernel, CGAL::Surface_mesh_cell_base_3<Kernel>>>;
using Triangulation =
    CGAL::Delaunay_triangulation_3<Kernel, CGAL::Triangulation_data_structure_3<VertexBase, CellBase>>;
using Complex = CGAL::Complex_2_in_triangulation_3<Triangulation>;
using Traits = Triangulation::Geom_traits;
using Point = Traits::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

// The functor Implicit_surface_3 evaluates. A mirror-symmetric surface makes the Delaunay
// refinement meet exactly co-spherical point sets, where two facets share their surface centre
// and Surface_mesher aborts ("already inserted on surface"); a smooth asymmetric ripple of one
// micron removes those ties. The vertices are projected onto the exact surface afterwards.
struct BodyFunction {
  const ImplicitBody* body;
  Traits::FT operator()(const Point& p) const {
    const double ripple = 1e-6 * std::sin(37.1 * p.x() + 11.3 * p.y() + 23.7 * p.z() + 0.5);
    return body->value(Eigen::Vector3d(p.x(), p.y(), p.z())) + ripple;
  }
};

// Where the ray from `inside` along `direction` leaves the body, by bisection; false when it
// does not leave within `reach`.
bool surface_point_along(const ImplicitBody& body, const Eigen::Vector3d& inside, const Eigen::Vector3d& direction,
                         double reach, Eigen::Vector3d& out) {
  if (body.value(inside) >= 0.0) return false;
  double lo = 0.0, hi = reach;
  if (body.value(inside + hi * direction) <= 0.0) return false;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (body.value(inside + mid * direction) < 0.0 ? lo : hi) = mid;
  }
  out = inside + 0.5 * (lo + hi) * direction;
  return true;
}

// Seeds: points on the surface above and beside the centre of every union primitive, so that
// the mesher starts on every limb, ear and the tail.
std::vector<Point> seed_points(const ImplicitBody& body, double reach) {
  std::vector<Point> seeds;
  // Directions off the axes: seeds from mirrored primitives must not be exact mirror images
  // of each other in degenerate (co-spherical) configurations the mesher trips over.
  const Eigen::Vector3d directions[] = {Eigen::Vector3d(0.13, 1.0, 0.07).normalized(),
                                        Eigen::Vector3d(0.11, -0.09, 1.0).normalized()};
  for (const auto& primitive : body.primitives()) {
    if (primitive.operation != PrimitiveOperation::kUnion) continue;
    const Eigen::Vector3d center = primitive.is_ellipsoid ? primitive.from : 0.5 * (primitive.from + primitive.to);
    for (const auto& direction : directions) {
      Eigen::Vector3d point;
      if (!surface_point_along(body, center, direction, reach, point)) continue;
      const Point seed(point.x(), point.y(), point.z());
      bool duplicate = false;
      for (const Point& other : seeds) duplicate = duplicate || CGAL::squared_distance(seed, other) < 1e-8;
      if (!duplicate) seeds.push_back(seed);
    }
  }
  return seeds;
}

CgalMesh run_surface_mesher(const ImplicitBody& body, const SurfaceMeshingOptions& options) {
  // Parts of CGAL draw from the (thread-local) default random generator, whose state depends on
  // whatever ran before in the process (and spatial sorting shuffles with std::rand); fixed seeds
  // make the mesh a function of the body alone.
  CGAL::get_default_random() = CGAL::Random(0);
  std::srand(0);
  Triangulation triangulation;
  // One at a time: a range insert would spatially sort with a shuffled order.
  for (const Point& seed : seed_points(body, 2.0 * options.bounding_radius)) triangulation.insert(seed);
  Complex complex(triangulation);
  const Eigen::Vector3d& c = options.bounding_center;
  const Traits::Sphere_3 sphere(Point(c.x(), c.y(), c.z()), options.bounding_radius * options.bounding_radius);
  if (body.value(c) >= 0.0) throw Error("surface meshing: the bounding-sphere centre is not inside the body");
  using Surface = CGAL::Implicit_surface_3<Traits, BodyFunction>;
  // The bisection precision is relative to the bounding radius (16 microns of 1.6 m); the
  // vertices are projected onto the surface exactly afterwards.
  const Surface surface(BodyFunction{&body}, sphere, 1e-5);
  const CGAL::Surface_mesh_default_criteria_3<Triangulation> criteria(options.angle_deg, options.radius,
                                                                      options.distance);
  CGAL::make_surface_mesh(complex, surface, criteria, CGAL::Manifold_tag(), 0);
  CgalMesh mesh;
  CGAL::facets_in_complex_2_to_triangle_mesh(complex, mesh);
  if (mesh.number_of_faces() == 0 || !CGAL::is_closed(mesh))
    throw Error("surface meshing: the mesher did not produce a closed surface");
  if (!PMP::is_outward_oriented(mesh)) PMP::reverse_face_orientations(mesh);
  return mesh;
}

}  // namespace

MeshedSurface mesh_implicit_surface(const ImplicitBody& body, const SurfaceMeshingOptions& options) {
  const CgalMesh initial = run_surface_mesher(body, options);
  MeshedSurface result;
  result.mesher_vertices = static_cast<int>(initial.number_of_vertices());

  // A closed mesh of near-equilateral triangles with edge L has about A / (sqrt(3)/2 L^2) vertices.
  const double area = PMP::area(initial);
  double edge = std::sqrt(2.0 * area / (std::sqrt(3.0) * options.target_vertices));
  CgalMesh mesh;
  for (int attempt = 0; attempt < 3; ++attempt) {
    mesh = initial;
    CGAL::get_default_random() = CGAL::Random(0);
    std::srand(0);
    PMP::isotropic_remeshing(faces(mesh), edge, mesh,
                             CGAL::parameters::number_of_iterations(options.remesh_iterations));
    mesh.collect_garbage();
    const double ratio = static_cast<double>(mesh.number_of_vertices()) / options.target_vertices;
    if (std::abs(ratio - 1.0) < 0.03) break;
    edge *= std::sqrt(ratio);  // Vertex count scales with 1 / L^2.
  }
  result.edge_length = edge;

  result.vertices.resize(mesh.number_of_vertices(), 3);
  for (auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    result.vertices.row(v.idx()) = body.project(Eigen::Vector3d(p.x(), p.y(), p.z()), options.projection_iterations);
  }
  result.faces.resize(mesh.number_of_faces(), 3);
  for (auto f : mesh.faces()) {
    int corner = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      result.faces(f.idx(), corner++) = static_cast<int>(v.idx());
  }
  return result;
}

}  // namespace varen::tools
