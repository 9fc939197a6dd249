#include "varen/registration/displacement_extension.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <string>
#include <vector>

#include "varen/model/error.h"
#include "varen/registration/arap.h"

namespace varen::registration {
namespace {

void check_inputs(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, const Eigen::MatrixX3d& displacement,
                  const Eigen::VectorXi& known) {
  const Eigen::Index V = vertices.rows();
  if (displacement.rows() != V || known.size() != V)
    throw Error("displacement extension: the mesh has " + std::to_string(V) + " vertices, the displacement " +
                std::to_string(displacement.rows()) + " rows and the known mask " + std::to_string(known.size()));
  if (faces.size() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= V))
    throw Error("displacement extension: a face index is outside the mesh's " + std::to_string(V) + " vertices");
  if (!vertices.allFinite() || !displacement.allFinite())
    throw Error("displacement extension: the vertices or the displacement are not finite");
}

// A third of each adjacent triangle's area; vertices on no triangle (or only degenerate ones) get
// the mean, so that M^-1 exists.
Eigen::VectorXd lumped_mass(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(vertices.rows());
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)), b = vertices.row(faces(f, 1)), c = vertices.row(faces(f, 2));
    const double third = (b - a).cross(c - a).norm() / 6.0;
    for (int k = 0; k < 3; ++k) mass[faces(f, k)] += third;
  }
  const double positive_mean = mass.sum() / std::max<Eigen::Index>(1, (mass.array() > 0.0).count());
  for (Eigen::Index v = 0; v < mass.size(); ++v)
    if (!(mass[v] > 0.0)) mass[v] = positive_mean > 0.0 ? positive_mean : 1.0;
  return mass;
}

// 1 for the unknown vertices joined to a known one through edges of positive Laplacian weight:
// on those the biharmonic system is definite. The others (a piece the known vertices do not
// reach) keep their displacement.
std::vector<char> reached_from_known(const Eigen::SparseMatrix<double>& laplacian, const Eigen::VectorXi& known) {
  std::vector<char> reached(static_cast<size_t>(known.size()), 0);
  std::vector<Eigen::Index> frontier;
  for (Eigen::Index v = 0; v < known.size(); ++v)
    if (known[v]) frontier.push_back(v);
  while (!frontier.empty()) {
    const Eigen::Index v = frontier.back();
    frontier.pop_back();
    for (Eigen::SparseMatrix<double>::InnerIterator it(laplacian, v); it; ++it) {
      const Eigen::Index w = it.row();
      if (w == v || it.value() >= 0.0 || known[w] || reached[static_cast<size_t>(w)]) continue;
      reached[static_cast<size_t>(w)] = 1;
      frontier.push_back(w);
    }
  }
  return reached;
}

}  // namespace

Eigen::MatrixX3d extend_displacement(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                     const Eigen::MatrixX3d& displacement, const Eigen::VectorXi& known) {
  check_inputs(vertices, faces, displacement, known);
  const Eigen::Index V = vertices.rows();
  const Eigen::SparseMatrix<double> laplacian = cotangent_laplacian(cotangent_weights(vertices, faces));
  const std::vector<char> reached = reached_from_known(laplacian, known);
  std::vector<Eigen::Index> unknown_index(static_cast<size_t>(V), -1);
  Eigen::Index unknowns = 0;
  for (Eigen::Index v = 0; v < V; ++v)
    if (reached[static_cast<size_t>(v)]) unknown_index[static_cast<size_t>(v)] = unknowns++;
  if (unknowns == 0) return displacement;

  const Eigen::VectorXd mass = lumped_mass(vertices, faces);
  const Eigen::SparseMatrix<double> bilaplacian = laplacian * mass.cwiseInverse().asDiagonal() * laplacian;
  // Q_uu d_u = -Q_uk d_k over the unknown rows u; the columns of vertices that are neither (a piece
  // no known vertex reaches) meet no row of u, as Q couples vertices two weighted edges apart.
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(unknowns, 3);
  for (Eigen::Index c = 0; c < bilaplacian.outerSize(); ++c) {
    const Eigen::Index uc = unknown_index[static_cast<size_t>(c)];
    for (Eigen::SparseMatrix<double>::InnerIterator it(bilaplacian, c); it; ++it) {
      const Eigen::Index ur = unknown_index[static_cast<size_t>(it.row())];
      if (ur < 0) continue;
      if (uc >= 0) {
        entries.emplace_back(ur, uc, it.value());
      } else {
        rhs.row(ur) -= it.value() * displacement.row(c);
      }
    }
  }
  Eigen::SparseMatrix<double> system(unknowns, unknowns);
  system.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
  if (solver.info() != Eigen::Success) throw Error("displacement extension: the sparse factorisation failed");
  const Eigen::MatrixX3d solved = solver.solve(rhs);
  if (!solved.allFinite()) throw Error("displacement extension: the solve gave non-finite displacements");

  Eigen::MatrixX3d extended = displacement;
  for (Eigen::Index v = 0; v < V; ++v)
    if (const Eigen::Index u = unknown_index[static_cast<size_t>(v)]; u >= 0) extended.row(v) = solved.row(u);
  return extended;
}

}  // namespace varen::registration
