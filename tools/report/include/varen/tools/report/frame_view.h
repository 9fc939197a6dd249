#pragma once
// The interactive 3D view of one registered frame in the report: the scan as points and the
// registration coloured by its mesh-to-scan heat map (the colours of the still picture,
// frame_figure.h), with toggles for each, drawn by the WebGL viewer of tools/webview. The data is
// embedded in the page as base64, so the report stays one file that opens offline.

#include <Eigen/Core>
#include <string>

#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"

namespace varen::tools {

struct FrameViewOptions {
  // At most this many scan points are embedded (an even stride through the scan), which keeps a
  // view near 0.6 MB of base64 with a full-resolution registration of 14k vertices.
  int max_points = 10000;
  double clip_mm = 40.0;  // Distances at and above this get the top heat-map colour (mm).
  int width = 600;        // Canvas size in CSS pixels.
  int height = 400;
};

// A <div class="view3d"> with its canvas, toggles and data. `mesh` (metres, with faces) and
// `scan` (metres) share a frame; `mesh_to_scan_mm` has one distance per vertex (mm); `caption` is
// HTML. Throws varen::Error for an empty scan, a mesh without faces, or a distance vector whose size
// differs from the vertex count.
std::string frame_view_html(const model::TriangleMesh& mesh, const model::PointCloud& scan,
                            const Eigen::VectorXd& mesh_to_scan_mm, const std::string& caption,
                            const FrameViewOptions& options = {});

// The scripts every page with frame views needs once (the viewer and the views' set-up), as one
// <script> element, and the views' CSS, which hides them on paper where the still pictures stay.
std::string frame_view_scripts();
std::string frame_view_style();

}  // namespace varen::tools
