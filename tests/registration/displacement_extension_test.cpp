// The biharmonic extension of a displacement field on meshes with known answers: a flat regular
// grid, where the discrete biharmonic fill reproduces affine and quadratic fields exactly, and a
// piece of the mesh no known vertex touches, which keeps what it was given.

#include "varen/registration/displacement_extension.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "varen/model/error.h"

namespace varen::registration {
namespace {

struct Grid {
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i faces;
  int side = 0;
};

// side x side vertices in the plane z = 0 with spacing h (metres), each square split along one
// diagonal: right isosceles triangles, so the cotangent Laplacian is the five-point stencil.
Grid flat_grid(int side, double h) {
  Grid grid;
  grid.side = side;
  grid.vertices.resize(side * side, 3);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) grid.vertices.row(i * side + j) << h * j, h * i, 0.0;
  grid.faces.resize(2 * (side - 1) * (side - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < side; ++i)
    for (int j = 0; j + 1 < side; ++j) {
      const int a = i * side + j, b = a + 1, c = a + side, d = c + 1;
      grid.faces.row(f++) << a, b, d;
      grid.faces.row(f++) << a, d, c;
    }
  return grid;
}

// 1 outside a disc of `radius` around the grid's middle, 0 inside.
Eigen::VectorXi known_outside_disc(const Grid& grid, double radius) {
  const Eigen::RowVector3d middle = grid.vertices.colwise().mean();
  Eigen::VectorXi known(grid.vertices.rows());
  for (Eigen::Index v = 0; v < known.size(); ++v) known[v] = (grid.vertices.row(v) - middle).norm() < radius ? 0 : 1;
  return known;
}

// The field, zeroed where it is unknown (the extension must not need those rows).
Eigen::MatrixX3d with_hole(const Eigen::MatrixX3d& field, const Eigen::VectorXi& known) {
  Eigen::MatrixX3d out = field;
  for (Eigen::Index v = 0; v < known.size(); ++v)
    if (!known[v]) out.row(v).setZero();
  return out;
}

TEST(DisplacementExtension, ReproducesAffineAndQuadraticFieldsOnAFlatGrid) {
  const Grid grid = flat_grid(25, 0.01);
  const Eigen::VectorXi known = known_outside_disc(grid, 0.07);
  ASSERT_GT(known.size() - known.sum(), 100);
  Eigen::MatrixX3d field(grid.vertices.rows(), 3);
  for (Eigen::Index v = 0; v < field.rows(); ++v) {
    const double x = grid.vertices(v, 0), y = grid.vertices(v, 1);
    // An affine field, and a paraboloid that no harmonic fill reproduces (its Laplacian is 4).
    field.row(v) << 0.3 * x - 0.2 * y + 0.01, x * x + y * y, 2.0 * x * y - 0.5 * x * x;
  }
  const Eigen::MatrixX3d extended = extend_displacement(grid.vertices, grid.faces, with_hole(field, known), known);
  double worst = 0.0;
  for (Eigen::Index v = 0; v < field.rows(); ++v) {
    if (known[v]) {
      EXPECT_EQ(extended.row(v), field.row(v)) << v;
    } else {
      worst = std::max(worst, (extended.row(v) - field.row(v)).cwiseAbs().maxCoeff());
    }
  }
  // The field is 1e-2 in size; what is left is the factorisation's rounding.
  EXPECT_LT(worst, 1e-11);
}

TEST(DisplacementExtension, APieceWithNoKnownVertexKeepsItsDisplacement) {
  Grid grid = flat_grid(8, 0.01);
  const Eigen::Index grid_vertices = grid.vertices.rows();
  grid.vertices.conservativeResize(grid_vertices + 3, 3);
  grid.vertices.bottomRows(3) << 1.0, 0.0, 0.0, 1.01, 0.0, 0.0, 1.0, 0.01, 0.0;
  grid.faces.conservativeResize(grid.faces.rows() + 1, 3);
  grid.faces.bottomRows(1) << grid_vertices, grid_vertices + 1, grid_vertices + 2;
  Eigen::VectorXi known = Eigen::VectorXi::Ones(grid.vertices.rows());
  known.tail(3).setZero();
  known[27] = 0;  // An inner grid vertex, filled from its known neighbours.
  Eigen::MatrixX3d field = Eigen::MatrixX3d::Constant(grid.vertices.rows(), 3, 0.002);
  field.bottomRows(3) << 0.01, 0.02, 0.03, 0.01, 0.02, 0.03, 0.01, 0.02, 0.03;
  field.row(27).setZero();
  const Eigen::MatrixX3d extended = extend_displacement(grid.vertices, grid.faces, field, known);
  for (Eigen::Index v = grid_vertices; v < grid.vertices.rows(); ++v)
    EXPECT_TRUE(extended.row(v).isApprox(field.row(v), 1e-8)) << extended.row(v);
  EXPECT_TRUE(extended.row(27).isApprox(Eigen::RowVector3d::Constant(0.002), 1e-8)) << extended.row(27);
}

TEST(DisplacementExtension, NothingUnknownOrNothingKnownReturnsTheInput) {
  const Grid grid = flat_grid(6, 0.01);
  const Eigen::MatrixX3d field = Eigen::MatrixX3d::Random(grid.vertices.rows(), 3);
  const Eigen::Index V = grid.vertices.rows();
  EXPECT_EQ(extend_displacement(grid.vertices, grid.faces, field, Eigen::VectorXi::Ones(V)), field);
  EXPECT_EQ(extend_displacement(grid.vertices, grid.faces, field, Eigen::VectorXi::Zero(V)), field);
}

TEST(DisplacementExtension, BadInputThrows) {
  const Grid grid = flat_grid(6, 0.01);
  const Eigen::Index V = grid.vertices.rows();
  const Eigen::MatrixX3d field = Eigen::MatrixX3d::Zero(V, 3);
  Eigen::VectorXi known = Eigen::VectorXi::Ones(V);
  known[14] = 0;
  EXPECT_THROW(extend_displacement(grid.vertices, grid.faces, Eigen::MatrixX3d::Zero(V - 1, 3), known), Error);
  EXPECT_THROW(extend_displacement(grid.vertices, grid.faces, field, Eigen::VectorXi::Ones(V + 2)), Error);
  Eigen::MatrixX3i bad_faces = grid.faces;
  bad_faces(0, 1) = static_cast<int>(V);
  EXPECT_THROW(extend_displacement(grid.vertices, bad_faces, field, known), Error);
  Eigen::MatrixX3d nan = field;
  nan(3, 2) = std::numeric_limits<double>::quiet_NaN();
  try {
    extend_displacement(grid.vertices, grid.faces, nan, known);
    FAIL() << "a NaN displacement was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace varen::registration
