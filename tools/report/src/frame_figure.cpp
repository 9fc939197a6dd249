#include "varen/tools/report/frame_figure.h"

#include <cmath>

#include "varen/model/error.h"
#include "varen/model/mesh_area.h"
#include "varen/tools/render/heat_map.h"
#include "varen/tools/render/point_splats.h"

namespace varen::tools {
RgbImage frame_figure(const model::TriangleMesh& mesh, const model::PointCloud& scan,
                      const Eigen::VectorXd& mesh_to_scan_mm, const FrameFigureOptions& options) {
  if (scan.empty()) throw Error("frame_figure: the scan has no points");
  if (mesh.num_faces() == 0) throw Error("frame_figure: the registration has no faces");
  if (mesh_to_scan_mm.size() != mesh.num_vertices()) {
    throw Error("frame_figure: " + std::to_string(mesh_to_scan_mm.size()) + " distances for " +
                std::to_string(mesh.num_vertices()) + " vertices");
  }
  Eigen::AlignedBox3d bounds;
  for (int v = 0; v < mesh.num_vertices(); ++v) bounds.extend(mesh.vertices.row(v).transpose());
  for (Eigen::Index i = 0; i < scan.size(); ++i) bounds.extend(scan.points.row(i).transpose());

  RenderOptions render;
  render.width = options.panel_width;
  render.height = options.panel_height;
  render.camera = camera_for_view(options.view, bounds,
                                  static_cast<double>(options.panel_width) / static_cast<double>(options.panel_height));

  const double spacing = std::sqrt(model::surface_area(mesh) / static_cast<double>(scan.size()));
  const RenderMesh splats =
      point_splats(scan.points, std::max(1e-4, options.splat_scale * spacing), options.scan_color);

  RenderMesh registration;
  registration.vertices = mesh.vertices;
  registration.faces = mesh.faces;

  RenderMesh heat = registration;
  heat.vertex_colors = heat_map_colors(mesh_to_scan_mm, options.clip_mm);

  return tile_images(
      {render_meshes({splats}, render), render_meshes({registration}, render), render_meshes({heat}, render)}, 3);
}

}  // namespace varen::tools
