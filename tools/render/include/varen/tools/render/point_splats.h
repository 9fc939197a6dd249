#pragma once
// Scans are point sets, the renderer draws triangles: each point becomes a small octahedron
// (8 triangles) so a scan can be drawn next to meshes with the same shading.

#include <Eigen/Core>

#include "varen/tools/render/software_renderer.h"

namespace varen::tools {

// A mesh of one octahedron of circumradius `radius` (metres) around each row of `points`
// (N x 3, metres): 6N vertices, 8N faces, flat `color` (RGB in [0, 1]). A radius near half the
// point spacing closes the surface without blurring it. Throws varen::Error when radius <= 0.
RenderMesh point_splats(const Eigen::MatrixX3d& points, double radius, const Eigen::Vector3d& color);

}  // namespace varen::tools
