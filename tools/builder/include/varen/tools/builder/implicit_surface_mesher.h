#pragma once
// Triangulates an ImplicitBody: CGAL's Delaunay surface mesher (manifold output), then CGAL
// isotropic remeshing to a wanted vertex count, then every vertex is put back on the implicit
// surface. Deterministic: the mesher is seeded with surface points found from the primitives,
// never with CGAL's time-seeded random points.

#include <Eigen/Core>

#include "varen/tools/builder/implicit_body.h"

namespace varen::tools {

struct SurfaceMeshingOptions {
  // Centre and radius of a sphere that contains the whole surface (metres); the centre must be
  // inside the body.
  Eigen::Vector3d bounding_center = Eigen::Vector3d::Zero();
  double bounding_radius = 1.6;
  // Surface_mesher criteria: minimum facet angle (degrees), maximum radius of a facet's Delaunay
  // ball and maximum distance from its centre to the surface (metres). Smaller distance keeps
  // thin parts (ears, tail tip) at the cost of more initial vertices.
  double angle_deg = 30.0;
  double radius = 0.02;
  double distance = 0.002;
  // Wanted vertex count after isotropic remeshing (the result lands within a few percent).
  int target_vertices = 3600;
  int remesh_iterations = 6;
  // Newton steps that move each remeshed vertex onto the implicit surface.
  int projection_iterations = 4;
};

struct MeshedSurface {
  Eigen::MatrixX3d vertices;  // V x 3 (metres).
  Eigen::MatrixX3i faces;     // F x 3, counter-clockwise seen from outside.
  int mesher_vertices = 0;    // Vertex count of the Surface_mesher output, before remeshing.
  double edge_length = 0.0;   // Target edge length used by the isotropic remeshing (metres).
};

// Throws varen::Error when the mesher output is not a single closed surface.
MeshedSurface mesh_implicit_surface(const ImplicitBody& body, const SurfaceMeshingOptions& options);

}  // namespace varen::tools
