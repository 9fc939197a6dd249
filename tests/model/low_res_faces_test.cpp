// Low-resolution faces derived from the full-resolution mesh and its vertex prefix: a 1-to-4
// midpoint subdivision gives back its coarse mesh; the official VAREN's prefix is applied by
// its vertex count and part names.

#include "varen/model/low_res_faces.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/io/model_preparation.h"

namespace varen::model {
namespace {

struct Mesh {
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i faces;
};

Mesh octahedron() {
  Mesh mesh;
  mesh.vertices.resize(6, 3);
  mesh.vertices << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  mesh.faces.resize(8, 3);
  mesh.faces << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  return mesh;
}

// Every edge's midpoint appended after the coarse vertices, each face split in four.
Mesh subdivided(const Mesh& coarse) {
  Mesh fine;
  std::vector<Eigen::RowVector3d> vertices;
  for (Eigen::Index v = 0; v < coarse.vertices.rows(); ++v) vertices.push_back(coarse.vertices.row(v));
  std::map<std::pair<int, int>, int> midpoint;
  const auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto found = midpoint.find(key);
    if (found != midpoint.end()) return found->second;
    vertices.push_back(0.5 * (coarse.vertices.row(a) + coarse.vertices.row(b)));
    return midpoint[key] = static_cast<int>(vertices.size()) - 1;
  };
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < coarse.faces.rows(); ++f) {
    const int a = coarse.faces(f, 0), b = coarse.faces(f, 1), c = coarse.faces(f, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    faces.emplace_back(a, ab, ca);
    faces.emplace_back(ab, b, bc);
    faces.emplace_back(ca, bc, c);
    faces.emplace_back(ab, bc, ca);
  }
  fine.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (size_t v = 0; v < vertices.size(); ++v) fine.vertices.row(static_cast<Eigen::Index>(v)) = vertices[v];
  fine.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) fine.faces.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  return fine;
}

// Each face as its corners rotated to start at the smallest: equal sets mean the same oriented mesh.
std::set<std::array<int, 3>> oriented(const Eigen::MatrixX3i& faces) {
  std::set<std::array<int, 3>> result;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    std::array<int, 3> corners = {faces(f, 0), faces(f, 1), faces(f, 2)};
    std::rotate(corners.begin(), std::min_element(corners.begin(), corners.end()), corners.end());
    result.insert(corners);
  }
  return result;
}

TEST(LowResFaces, ASubdivisionGivesBackItsCoarseMesh) {
  const Mesh coarse = octahedron();
  Mesh fine = subdivided(coarse);
  EXPECT_EQ(oriented(derive_low_res_faces(fine.vertices, fine.faces, 6)), oriented(coarse.faces));
  // Twice subdivided, prefix of the once-subdivided mesh: its 32 faces.
  const Mesh finer = subdivided(fine);
  EXPECT_EQ(oriented(derive_low_res_faces(finer.vertices, finer.faces, static_cast<int>(fine.vertices.rows()))),
            oriented(fine.faces));
  // The whole mesh as prefix: the faces themselves.
  EXPECT_EQ(derive_low_res_faces(coarse.vertices, coarse.faces, 6), coarse.faces);
  EXPECT_THROW(derive_low_res_faces(coarse.vertices, coarse.faces, 0), Error);
  EXPECT_THROW(derive_low_res_faces(coarse.vertices, coarse.faces, 7), Error);
}

TEST(LowResFaces, VarensLayoutGetsItsPrefixAndTheFlagOverridesIt) {
  // VAREN's sizes and joint names, with parts named after the joints as in VAREN.pkl, no prefix.
  testing::RandomModelSpec spec = testing::RandomModelSpec::varen_sized();
  spec.low_res_vertex_count = spec.num_vertices;
  BodyModel varen = testing::make_random_model(spec);
  varen.faces_low.resize(0, 3);
  for (size_t j = 0; j < varen.joint_names.size(); ++j)
    varen.parts[varen.joint_names[j]] = {static_cast<int>(j)};
  ModelPreparationOptions options;
  options.axes = "x-forward,y-up";
  const BodyModel prepared = prepare_model(varen, "VAREN.pkl", options).model;
  EXPECT_EQ(prepared.low_res_vertex_count, 3647);
  EXPECT_GT(prepared.faces_low.rows(), 0);
  EXPECT_LT(prepared.faces_low.maxCoeff(), 3647);
  options.low_res_vertices = 1000;
  EXPECT_EQ(prepare_model(varen, "VAREN.pkl", options).model.low_res_vertex_count, 1000);
  options.low_res_vertices = spec.num_vertices + 1;
  EXPECT_THROW(prepare_model(varen, "VAREN.pkl", options), Error);
  // Another vertex count: no prefix is assumed.
  options.low_res_vertices = 0;
  spec.num_vertices = 13000;
  spec.low_res_vertex_count = 13000;
  BodyModel other = testing::make_random_model(spec);
  for (size_t j = 0; j < other.joint_names.size(); ++j) other.parts[other.joint_names[j]] = {static_cast<int>(j)};
  EXPECT_EQ(prepare_model(other, "other.pkl", options).model.low_res_vertex_count, 13000);
}

}  // namespace
}  // namespace varen::model
