#pragma once
// Figure-9-style pictures of one registered frame (VAREN paper, Fig. 9): the scan, the
// registration, and the registration coloured by its mesh-to-scan distance, side by side, all
// from the same camera, drawn with the toolkit's renderer (render.h).

#include <Eigen/Core>

#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"
#include "varen/tools/render/png.h"
#include "varen/tools/render/software_renderer.h"

namespace varen::tools {

struct FrameFigureOptions {
  int panel_width = 400;  // Pixels of each of the three panels.
  int panel_height = 300;
  // Distances at and above this are the top colour of the heat map (millimetres). 40 mm as in
  // the paper's figure; lower it to see the structure of small errors.
  double clip_mm = 40.0;
  ViewName view = ViewName::side;
  // Scan points are drawn as octahedra of radius splat_scale * sqrt(area / N) (the mean spacing of
  // N points spread evenly over the registration's area): 0.6 closes the surface without blurring.
  double splat_scale = 0.6;
  Eigen::Vector3d scan_color{0.55, 0.60, 0.66};  // Flat RGB of the scan points, in [0, 1].
};

// The three panels tiled left to right (scan, registration, heat map). `mesh` is the registration
// (metres, with faces), `scan` its scan in the same frame; `mesh_to_scan_mm` (V entries) the
// distance of each vertex to its nearest scan point in mm. Throws varen::Error for an empty scan,
// a mesh without faces, or a distance vector whose size differs from the vertex count.
RgbImage frame_figure(const model::TriangleMesh& mesh, const model::PointCloud& scan,
                      const Eigen::VectorXd& mesh_to_scan_mm, const FrameFigureOptions& options = {});

}  // namespace varen::tools
