#include "varen/tools/report/learning_figure.h"

#include <cmath>
#include <limits>

#include "varen/learning/muscle_drivers.h"
#include "varen/model/error.h"
#include "varen/model/io/params_io.h"
#include "varen/model/mesh_area.h"
#include "varen/tools/evaluation/accuracy.h"
#include "varen/tools/render/heat_map.h"
#include "varen/tools/render/point_splats.h"

namespace varen::tools {
namespace {

RenderMesh drawn(const model::TriangleMesh& mesh) {
  RenderMesh out;
  out.vertices = mesh.vertices;
  out.faces = mesh.faces;
  return out;
}

std::string frame_key(const learning::TrackedFrame& frame) {
  return frame.horse + "/" + frame.sequence + "/" + frame.frame;
}

}  // namespace

LearningFigure learning_figure(const learning::PosedRows& posed, const std::vector<learning::DeformerRow>& rows,
                               const LearningFigureOptions& options) {
  if (posed.meshes.size() != rows.size() || rows.empty())
    throw Error("learning figure: " + std::to_string(posed.meshes.size()) + " posed meshes for " +
                std::to_string(rows.size()) + " rows");
  if (posed.scan.empty()) throw Error("learning figure: the frame's scan has no points");
  Eigen::Index total = posed.scan.size();
  for (const model::TriangleMesh& mesh : posed.meshes) total += mesh.num_vertices();
  Eigen::MatrixX3d points(total, 3);
  Eigen::Index at = 0;
  for (const model::TriangleMesh& mesh : posed.meshes) {
    points.middleRows(at, mesh.num_vertices()) = mesh.vertices;
    at += mesh.num_vertices();
  }
  points.bottomRows(posed.scan.size()) = posed.scan.points;
  const double aspect = static_cast<double>(options.panel_width) / options.panel_height;
  RenderOptions first, second;
  first.width = second.width = options.panel_width;
  first.height = second.height = options.panel_height;
  first.camera = camera_for_points(options.first_view, points, aspect);
  second.camera = camera_for_points(options.second_view, points, aspect);

  LearningFigure figure;
  const double spacing = std::sqrt(model::surface_area(posed.meshes.front()) / static_cast<double>(posed.scan.size()));
  std::vector<RgbImage> panels = {render_meshes(
      {point_splats(posed.scan.points, std::max(1e-4, options.splat_scale * spacing), options.scan_color)}, first)};
  int coloured = -1;
  for (size_t r = 0; r < rows.size(); ++r)
    if (rows[r].model.muscles && rows[r].correctives != model::PoseCorrectives::None) coloured = static_cast<int>(r);
  if (coloured >= 0) {
    figure.coloured_row = rows[coloured].name;
    RenderMesh parts = drawn(posed.meshes[coloured]);
    parts.vertex_colors = category_colors(learning::vertex_part_joints(rows[coloured].model));
    RenderMesh drivers = parts;
    drivers.vertex_colors = category_colors(learning::muscle_driver_labels(rows[coloured].model, posed.params));
    panels.push_back(render_meshes({parts}, first));
    panels.push_back(render_meshes({drivers}, first));
  } else {
    panels.emplace_back(options.panel_width, options.panel_height, 255, 255, 255);
    panels.emplace_back(options.panel_width, options.panel_height, 255, 255, 255);
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    const model::TriangleMesh& mesh = posed.meshes[r];
    RenderMesh plain = drawn(mesh);
    plain.color = category_color(static_cast<int>(r));
    RenderMesh heat = drawn(mesh);
    heat.vertex_colors =
        heat_map_colors(1e3 * nearest_scan_distances(mesh.vertices, posed.scan.points), options.clip_mm);
    panels.push_back(render_meshes({plain}, first));
    panels.push_back(render_meshes({heat}, first));
    panels.push_back(render_meshes({heat}, second));
  }
  figure.image = tile_images(panels, 3);
  return figure;
}

std::vector<learning::TrackedFrame> learning_figure_frames(const BatchOutputs& outputs,
                                                           const learning::HoldoutOptions& holdout,
                                                           const model::BodyModel& run_model,
                                                           const std::vector<std::string>& requested) {
  std::vector<learning::TrackedFrame> held_out;
  for (learning::TrackedFrame& frame : learning::list_tracked_frames(outputs, holdout))
    if (frame.role != learning::FrameRole::Training) held_out.push_back(std::move(frame));
  for (const std::string& key : requested) {
    bool found = false;
    for (const learning::TrackedFrame& frame : held_out) found = found || frame_key(frame) == key;
    if (!found)
      throw file_error(outputs.root,
                       "figure frame '" + key + "' is not one of the held-out frames (HORSE/SEQUENCE/FRAME)");
  }
  std::vector<learning::TrackedFrame> chosen;
  for (const learning::FrameRole role : {learning::FrameRole::HeldOutFrame, learning::FrameRole::HeldOutHorse}) {
    const learning::TrackedFrame* best = nullptr;
    double farthest = -1.0;
    for (const learning::TrackedFrame& frame : held_out) {
      if (frame.role != role) continue;
      bool named = false;
      for (const std::string& key : requested) named = named || frame_key(frame) == key;
      const double angles =
          named ? std::numeric_limits<double>::infinity()
                : model::read_params(frame.dir + "/params.json", run_model).body_pose.rowwise().squaredNorm().sum();
      if (angles > farthest) {
        farthest = angles;
        best = &frame;
      }
    }
    if (best) chosen.push_back(*best);
  }
  return chosen;
}

}  // namespace varen::tools
