#include "varen/tools/report/frame_view.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/tools/render/heat_map.h"
#include "varen/tools/report/base64.h"
#include "varen/tools/webview/scene_viewer_script.h"
#include "varen/tools/webview/typed_arrays.h"

namespace varen::embedded {
extern const char* const frame_view_js;
}  // namespace varen::embedded

namespace varen::tools {
namespace {

constexpr double kMillimetresPerMetre = 1e3;

// Every k-th point so that at most `max_points` remain, in scan order.
Eigen::MatrixX3d strided_points(const Eigen::MatrixX3d& points, int max_points) {
  const Eigen::Index stride = std::max<Eigen::Index>(1, (points.rows() + max_points - 1) / std::max(1, max_points));
  Eigen::MatrixX3d kept((points.rows() + stride - 1) / stride, 3);
  for (Eigen::Index i = 0; i < kept.rows(); ++i) kept.row(i) = points.row(i * stride);
  return kept;
}

}  // namespace

std::string frame_view_html(const model::TriangleMesh& mesh, const model::PointCloud& scan,
                            const Eigen::VectorXd& mesh_to_scan_mm, const std::string& caption,
                            const FrameViewOptions& options) {
  if (scan.empty()) throw Error("frame view: the scan has no points");
  if (mesh.faces.rows() == 0) throw Error("frame view: the registration has no faces");
  if (mesh_to_scan_mm.size() != mesh.vertices.rows())
    throw Error("frame view: " + std::to_string(mesh_to_scan_mm.size()) + " distances for " +
                std::to_string(mesh.vertices.rows()) + " vertices");
  bool wide = false;
  const std::string faces = index_bytes(mesh.faces, &wide);
  // Millimetres: the unit of the report's figures; the viewer only needs one unit for both.
  const nlohmann::json data = {
      {"points", base64_encode(float32_bytes(strided_points(scan.points, options.max_points), kMillimetresPerMetre))},
      {"vertices", base64_encode(float32_bytes(mesh.vertices, kMillimetresPerMetre))},
      {"faces", base64_encode(faces)},
      {"wide_indices", wide},
      {"colors", base64_encode(rgb8_bytes(heat_map_colors(mesh_to_scan_mm, options.clip_mm)))}};
  return "<div class=\"view3d\">\n<canvas class=\"view-canvas\" style=\"width: " + std::to_string(options.width) +
         "px; height: " + std::to_string(options.height) +
         "px\"></canvas>\n<div><label><input type=\"checkbox\" class=\"show-points\" checked/> scan</label> "
         "<label><input type=\"checkbox\" class=\"show-mesh\" checked/> registration (heat map)</label> "
         "<span class=\"note\">drag to rotate, wheel to zoom</span></div>\n<div class=\"view-caption\">" +
         caption + "</div>\n<script type=\"application/json\" class=\"view-data\">" + data.dump() +
         "</script>\n</div>\n";
}

std::string frame_view_scripts() {
  const std::string code = scene_viewer_script() + "\n" + embedded::frame_view_js;
  // Inline, the text "</script" would end the element early and spill the rest into the page.
  if (code.find("</script") != std::string::npos) throw Error("frame view: the viewer script holds \"</script\"");
  return "<script>\n" + code + "\n</script>\n";
}

std::string frame_view_style() {
  return ".view3d { display: inline-block; vertical-align: top; margin: 8px 16px 16px 0; font-size: 13px; }\n"
         ".view3d canvas { display: block; border: 1px solid #ddd; cursor: move; }\n"
         "@media print { .view3d { display: none; } }";
}

}  // namespace varen::tools
