// TriangleTree on two triangles whose answers are known by hand: the unit square in z = 0 and a
// triangle above it in z = 1.
#include "varen/model/spatial/triangle_tree.h"

#include <gtest/gtest.h>

#include "varen/model/error.h"

namespace varen::model {
namespace {

struct TwoLayers {
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i faces;
  TwoLayers() {
    vertices.resize(7, 3);
    vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,  // The square.
        0, 0, 1, 1, 0, 1, 0, 1, 1;                   // The triangle above it.
    faces.resize(3, 3);
    faces << 0, 1, 2, 0, 2, 3, 4, 5, 6;
  }
};

TEST(TriangleTree, ClosestPointIsTheFootOnTheNearestFace) {
  const TwoLayers mesh;
  const TriangleTree tree(mesh.vertices, mesh.faces);
  EXPECT_EQ(tree.num_faces(), 3);
  const TriangleTree::SurfacePoint below = tree.closest_point(Eigen::Vector3d(0.75, 0.25, -0.5));
  EXPECT_EQ(below.face, 0);
  EXPECT_LT((below.point - Eigen::Vector3d(0.75, 0.25, 0.0)).norm(), 1e-15);
  EXPECT_EQ(tree.closest_point(Eigen::Vector3d(0.2, 0.2, 0.9)).face, 2);
  // Outside the square the nearest point is on its border.
  EXPECT_NEAR(tree.squared_distance(Eigen::Vector3d(2.0, 0.5, 0.0)), 1.0, 1e-15);
}

TEST(TriangleTree, RayHitsTheFirstFaceAlongIt) {
  const TwoLayers mesh;
  const TriangleTree tree(mesh.vertices, mesh.faces);
  const auto down = tree.first_ray_hit(Eigen::Vector3d(0.2, 0.2, 2.0), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(down.has_value());
  EXPECT_EQ(down->face, 2);
  EXPECT_LT((down->point - Eigen::Vector3d(0.2, 0.2, 1.0)).norm(), 1e-15);
  // Beyond the upper triangle's hypotenuse the ray reaches the square.
  const auto past = tree.first_ray_hit(Eigen::Vector3d(0.9, 0.8, 2.0), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(past.has_value());
  EXPECT_EQ(past->face, 0);
  EXPECT_FALSE(tree.first_ray_hit(Eigen::Vector3d(0.2, 0.2, 2.0), Eigen::Vector3d(0, 0, 1)).has_value());
}

TEST(TriangleTree, SegmentHitsOnlyWhenItCrossesAFace) {
  const TwoLayers mesh;
  const TriangleTree tree(mesh.vertices, mesh.faces);
  EXPECT_TRUE(tree.segment_hits(Eigen::Vector3d(0.5, 0.5, -1.0), Eigen::Vector3d(0.5, 0.5, 0.5)));
  EXPECT_FALSE(tree.segment_hits(Eigen::Vector3d(0.5, 0.5, 0.1), Eigen::Vector3d(0.5, 0.5, 0.5)));
}

TEST(TriangleTree, RejectsAMeshWithoutFacesOrWithABadIndex) {
  const TwoLayers mesh;
  EXPECT_THROW(TriangleTree(mesh.vertices, Eigen::MatrixX3i(0, 3)), Error);
  Eigen::MatrixX3i bad = mesh.faces;
  bad(1, 2) = 7;
  EXPECT_THROW(TriangleTree(mesh.vertices, bad), Error);
}

}  // namespace
}  // namespace varen::model
