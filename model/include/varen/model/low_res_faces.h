#pragma once
// Triangles over a model's low-resolution vertex prefix, derived from its full-resolution faces
// when the file gives none (the official VAREN keeps the 3647 hSMAL+ vertices as the prefix of
// its 13873 but ships only the full-resolution faces).
//
// Every vertex outside the prefix joins the prefix vertex nearest to it along the full mesh's
// edges (a geodesic Voronoi partition, so a vertex never joins a vertex across a gap such as the
// one between the legs); each full-resolution face whose corners lie in three different regions
// becomes the triangle of those three prefix vertices (the dual of the partition), keeping the
// face's orientation. On a 1-to-4 midpoint subdivision this recovers the coarse mesh; on any
// refinement it gives a closed-enough triangulation of the prefix for the low-resolution fit's
// closest-point and normal queries.

#include <Eigen/Core>

namespace varen::model {

// The derived F_low x 3 faces over vertices [0, prefix) of the mesh (`faces`: F x 3 indices
// into `num_vertices` vertices; `vertices`: num_vertices x 3 positions, metres, giving the edge
// lengths). Each unordered triangle appears once. Throws varen::Error when prefix is outside
// [1, num_vertices] or no face spans three regions.
Eigen::MatrixX3i derive_low_res_faces(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, int prefix);

}  // namespace varen::model
