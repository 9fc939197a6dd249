// Surface distance without vertex correspondence, on meshes whose answer is known: a mesh and
// itself, two concentric spheres 10 mm apart, a mesh and its own re-triangulation.
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "varen/model/error.h"
#include "varen/tools/evaluation/surface_distance.h"
#include "varen/tools/geometry/midpoint_subdivision.h"

namespace {

namespace tools = varen::tools;
using varen::model::TriangleMesh;

// An icosahedron subdivided `levels` times, vertices on the sphere of `radius` (metres).
TriangleMesh icosphere(int levels, double radius) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  mesh.vertices.resize(12, 3);
  mesh.vertices << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1,
      -t, 0, -1, -t, 0, 1;
  mesh.faces.resize(20, 3);
  mesh.faces << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9,
      4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  for (int level = 0; level < levels; ++level) {
    const tools::Subdivision finer = tools::subdivide_midpoints(mesh.vertices, mesh.faces);
    mesh.vertices = finer.vertices;
    mesh.faces = finer.faces;
  }
  mesh.vertices = mesh.vertices.rowwise().normalized() * radius;
  return mesh;
}

std::vector<int> all_vertices(const TriangleMesh& mesh) {
  std::vector<int> ids(static_cast<size_t>(mesh.num_vertices()));
  for (int v = 0; v < mesh.num_vertices(); ++v) ids[static_cast<size_t>(v)] = v;
  return ids;
}

tools::SurfaceDistanceOptions coarse() {
  tools::SurfaceDistanceOptions options;
  options.sample_area = 4e-4;  // 2 cm apart: about 31000 samples on the unit sphere.
  return options;
}

TEST(SurfaceDistance, MeshToItselfIsZero) {
  const TriangleMesh sphere = icosphere(3, 1.0);
  const tools::SurfaceDistance d =
      tools::surface_distance(sphere, sphere, tools::surface_samples(sphere, coarse()), all_vertices(sphere));
  EXPECT_LT(d.to_truth.max, 1e-9);
  EXPECT_LT(d.from_truth.max, 1e-9);
  EXPECT_EQ(d.to_truth.count, sphere.num_vertices());
  EXPECT_GT(d.from_truth.count, 30000);
}

TEST(SurfaceDistance, SphereToLargerSphereIsTheRadiusDifferenceBothWays) {
  // Level 5: faces sag at most ~0.3 mm inside their sphere, the tolerance below.
  const TriangleMesh registered = icosphere(5, 1.0), truth = icosphere(4, 1.01);
  const tools::SurfaceDistance d =
      tools::surface_distance(registered, truth, tools::surface_samples(truth, coarse()), all_vertices(registered));
  for (const varen::registration::DistanceStats* s : {&d.to_truth, &d.from_truth}) {
    EXPECT_NEAR(s->mean, 10.0, 1.0);
    EXPECT_NEAR(s->median, 10.0, 1.0);
    EXPECT_NEAR(s->max, 10.0, 1.5);
  }
  EXPECT_EQ(d.to_truth.count, registered.num_vertices());
}

TEST(SurfaceDistance, RetriangulatedMeshIsAtZeroDistance) {
  // Midpoint subdivision without projecting: the same surface, other vertices and triangles.
  const TriangleMesh truth = icosphere(2, 1.0);
  const tools::Subdivision finer = tools::subdivide_midpoints(truth.vertices, truth.faces);
  TriangleMesh registered;
  registered.vertices = finer.vertices;
  registered.faces = finer.faces;
  ASSERT_NE(registered.num_vertices(), truth.num_vertices());
  const tools::SurfaceDistance d =
      tools::surface_distance(registered, truth, tools::surface_samples(truth, coarse()), all_vertices(registered));
  EXPECT_LT(d.to_truth.max, 1e-6);
  EXPECT_LT(d.from_truth.max, 1e-6);
}

TEST(SurfaceDistance, SubsetCountsOnlyItsVerticesAndTheSamplesNearItsTriangles) {
  // The upper half of the registration is exact; the lower half bulges out by 5 cm.
  const TriangleMesh truth = icosphere(3, 1.0);
  TriangleMesh registered = truth;
  std::vector<int> upper;
  for (int v = 0; v < registered.num_vertices(); ++v) {
    if (registered.vertices(v, 2) > 0.0) {
      upper.push_back(v);
    } else {
      registered.vertices.row(v) *= 1.05;
    }
  }
  const tools::SurfaceDistance d =
      tools::surface_distance(registered, truth, tools::surface_samples(truth, coarse()), upper);
  EXPECT_EQ(d.to_truth_subset.count, static_cast<int>(upper.size()));
  EXPECT_LT(d.to_truth_subset.max, 1e-6);
  EXPECT_GT(d.to_truth.max, 40.0);
  // True samples attached to upper triangles mostly sit on them; only those along the seam, on
  // a true triangle whose registered twin bulges, are a little away.
  EXPECT_LT(d.from_truth_subset.median, 1e-6);
  EXPECT_LT(d.from_truth_subset.mean, 1.0);
  EXPECT_GT(d.from_truth_subset.count, d.from_truth.count / 4);
  EXPECT_LT(d.from_truth_subset.count, d.from_truth.count * 3 / 4);
  EXPECT_GT(d.from_truth.max, 40.0);
}

TEST(SurfaceDistance, SampleCountFollowsTheStatedDensity) {
  const TriangleMesh sphere = icosphere(4, 1.0);
  const Eigen::MatrixX3d samples = tools::surface_samples(sphere, coarse());
  double area = 0.0;
  for (int f = 0; f < sphere.num_faces(); ++f) {
    const Eigen::Vector3d a = sphere.vertices.row(sphere.faces(f, 0)), b = sphere.vertices.row(sphere.faces(f, 1)),
                          c = sphere.vertices.row(sphere.faces(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  EXPECT_NEAR(static_cast<double>(samples.rows()), area / 4e-4, 1.0);
  EXPECT_EQ(samples, tools::surface_samples(sphere, coarse()));  // Deterministic.
}

TEST(SurfaceDistance, WhatTheScanSawLeavesTheUnseenGuessOut) {
  // The registration matches the truth on its upper half and guesses the lower half 20 mm too wide;
  // the scan saw the top only (points about 20 mm apart above z = 0.2, seen within 30 mm). Faces
  // that cross z = 0 reach z = 0.08 at most (edges are about 0.08 long), below what was seen.
  const TriangleMesh truth = icosphere(4, 1.0);
  TriangleMesh registered = truth;
  for (int v = 0; v < registered.num_vertices(); ++v)
    if (registered.vertices(v, 2) < 0.0) registered.vertices.row(v) *= 1.02;
  const Eigen::MatrixX3d samples = tools::surface_samples(truth, coarse());
  const TriangleMesh dense = icosphere(6, 1.0);
  tools::SeenByScan seen;
  seen.radius = 0.03;
  std::vector<Eigen::RowVector3d> top;
  for (int v = 0; v < dense.num_vertices(); ++v)
    if (dense.vertices(v, 2) > 0.2) top.push_back(dense.vertices.row(v));
  seen.scan.resize(static_cast<Eigen::Index>(top.size()), 3);
  for (size_t i = 0; i < top.size(); ++i) seen.scan.row(static_cast<Eigen::Index>(i)) = top[i];

  const tools::SurfaceDistance d = tools::surface_distance(registered, truth, samples, all_vertices(registered), seen);
  EXPECT_GT(d.to_truth.mean, 5.0);
  EXPECT_GT(d.from_truth.mean, 5.0);
  EXPECT_LT(d.to_truth_seen.max, 1e-9);
  EXPECT_LT(d.from_truth_seen.max, 1e-9);
  // The cap above z = 0.17 is 41.5 % of the sphere.
  EXPECT_NEAR(static_cast<double>(d.to_truth_seen.count) / registered.num_vertices(), 0.415, 0.03);
  EXPECT_NEAR(static_cast<double>(d.from_truth_seen.count) / static_cast<double>(samples.rows()), 0.415, 0.03);
  // A vertex counts by where its closest true point lies, not by its own distance to the scan:
  // the top pushed 40 mm out (beyond the radius) still counts, and shows its 40 mm.
  TriangleMesh lifted = registered;
  for (int v = 0; v < lifted.num_vertices(); ++v)
    if (lifted.vertices(v, 2) > 0.0) lifted.vertices.row(v) *= 1.04;
  const tools::SurfaceDistance off = tools::surface_distance(lifted, truth, samples, all_vertices(lifted), seen);
  EXPECT_EQ(off.to_truth_seen.count, d.to_truth_seen.count);
  EXPECT_NEAR(off.to_truth_seen.mean, 40.0, 0.5);

  const tools::SurfaceDistance unasked = tools::surface_distance(registered, truth, samples, all_vertices(registered));
  EXPECT_EQ(unasked.to_truth_seen.count, 0);
  EXPECT_EQ(unasked.from_truth_seen.count, 0);
  seen.radius = 0.0;
  EXPECT_THROW(tools::surface_distance(registered, truth, samples, all_vertices(registered), seen), varen::Error);
}

TEST(SurfaceDistance, MeshWithoutFacesIsAnError) {
  TriangleMesh points = icosphere(1, 1.0);
  points.faces.resize(0, 3);
  EXPECT_THROW(tools::surface_samples(points), varen::Error);
  const TriangleMesh sphere = icosphere(1, 1.0);
  EXPECT_THROW(tools::surface_distance(points, sphere, sphere.vertices, {}), varen::Error);
}

}  // namespace
