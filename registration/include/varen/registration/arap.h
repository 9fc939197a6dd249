#pragma once
// The as-rigid-as-possible energy of Sorkine and Alexa (2007) with cotangent weights, split into
// the pieces a local/global solver needs (libigl's precompute/solve style):
//
//   E(X, R) = 1/2 sum_i sum_{j in N(i)} w_ij |(x_i - x_j) - R_i (r_i - r_j)|^2
//
// with r the rest vertices, x the deformed ones (both V x 3, metres), R_i one rotation per vertex
// and w_ij = (cot alpha_ij + cot beta_ij) / 2 over the two angles facing edge ij. For fixed R the
// gradient in X is 2 (L X - B): L = D - W is the V x V cotangent Laplacian and B the V x 3
// right-hand side of arap_rhs; for fixed X the best R_i is the local step of arap_rotations.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace varen::registration {

using Rotations = std::vector<Eigen::Matrix3d>;

// The symmetric V x V matrix of edge weights w_ij (zero diagonal) of the triangle mesh (`rest`
// V x 3, `faces` F x 3). Every mesh edge is stored, even where its weight is zero, so the pattern
// is the mesh's adjacency. Negative weights (edges facing two obtuse angles) are clamped to zero so
// that every term of E stays non-negative and L stays a graph Laplacian (positive semi-definite).
Eigen::SparseMatrix<double> cotangent_weights(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& faces);

// L = diag(row sums of W) - W, same pattern as W plus the diagonal.
Eigen::SparseMatrix<double> cotangent_laplacian(const Eigen::SparseMatrix<double>& weights);

// The local step: for each vertex the rotation minimising its share of E, from the SVD of
// S_i = sum_j w_ij (r_i - r_j)(x_i - x_j)^T (reflections turned into the nearest rotation).
// Vertices without edges get the identity. `threads` >= 1 split the vertices.
Rotations arap_rotations(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                         const Eigen::MatrixX3d& current, int threads = 1);

// B (V x 3): row i = sum_j w_ij / 2 (R_i + R_j)(r_i - r_j).
Eigen::MatrixX3d arap_rhs(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                          const Rotations& rotations);

// E(X, R) as defined above (square metres).
double arap_energy(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                   const Eigen::MatrixX3d& current, const Rotations& rotations);

}  // namespace varen::registration
