#pragma once
// A displacement field over a triangle mesh, carried from the vertices where it is known into the
// rest of the mesh: the smooth fill of the parts a scanner does not see (the belly between the
// legs, the inner thighs), so that they move with the surface around them instead of staying
// where the model put them.
//
// The unknown displacements minimise the discrete biharmonic energy of each coordinate,
//   E(d) = d^T L M^-1 L d,
// with the known ones held: L the cotangent Laplacian of the mesh (arap.h, obtuse weights clamped
// to zero), M its lumped mass (a third of each adjacent triangle's area). Unlike a harmonic fill
// (L d = 0), which meets the known values with a kink and flattens towards the hole's middle, the
// biharmonic one continues their slope into the hole: it reproduces an affine field exactly on a
// flat mesh, and a quadratic one on a regular grid. An unknown vertex that no path of edges of
// positive weight joins to a known one (a piece of the mesh the known vertices do not reach)
// keeps the displacement it was given.

#include <Eigen/Core>

namespace varen::registration {

// `vertices` V x 3 (metres; the geometry the energy is measured on), `faces` F x 3,
// `displacement` V x 3 (any unit; its rows where `known` is 0 are replaced), `known` V: 1 where
// the displacement is kept. Returns the V x 3 extended field; the known rows are returned as
// given. Throws varen::Error when the sizes disagree, a face index is outside [0, V), the input
// is not finite, or the sparse factorisation fails.
Eigen::MatrixX3d extend_displacement(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                     const Eigen::MatrixX3d& displacement, const Eigen::VectorXi& known);

}  // namespace varen::registration
