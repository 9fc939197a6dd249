// `varen render`: pictures of meshes or of model instances, written as PNG.
//
//   varen render scan.ply fit.ply --out overlay.png --view side,front
//   varen render --model M --colors parts --out parts.png --view side,front
//   varen render --betas 2 --betas -2 --pose Neck=0,0,-30 --out shapes.png
//   varen render --random-shapes 6 --seed 3 --out figure3.png --columns 3
//   varen render --params frame_000120.params.json --colors muscles --out muscles.png
//
// MESH files (PLY, OBJ, OFF) are drawn together in one scene, one colour each (their own
// vertex colours when they have them). Without MESH files the model is drawn instead: once per
// --params file, once per --betas, and --random-shapes times with betas drawn from N(0, 1);
// --pose sets joint rotations on top of all of them. Every view
// of --view is a tile; the tiles of one instance form a row unless --columns says otherwise.
// Each tile is framed on its own instance, unless --same-scale frames every tile of a view with
// one camera fitted to all instances, so that their sizes compare.

#include <cmath>
#include <random>
#include <sstream>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/render/png.h"
#include "varen/tools/render/software_renderer.h"

namespace varen::cli {
namespace {

struct RenderFlags {
  std::vector<std::string> meshes;
  std::string out;
  std::string views = "side";
  int width = 800;
  int height = 600;
  int columns = 0;
  std::string colors = "none";
  ModelFlags model;
  model::Units units = model::Units::Auto;
  std::vector<std::string> params;
  std::vector<std::string> betas;
  std::vector<std::string> poses;
  int random_shapes = 0;
  int random_betas = 0;
  unsigned seed = 1;
  bool low_res = false;
  bool no_muscles = false;
  bool same_scale = false;
};

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) parts.push_back(part);
  return parts;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& flag) {
  std::vector<double> values;
  for (const std::string& item : split(text, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(values.back())) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error(flag + ": '" + text + "' is not a comma-separated list of numbers");
    }
  }
  return values;
}

// Per-vertex labels of `model` for --colors, for a mesh of `vertex_count` vertices (the full
// mesh or the low-resolution prefix).
Eigen::VectorXi color_labels(const model::BodyModel& model, const std::string& colors, int vertex_count) {
  Eigen::VectorXi labels = Eigen::VectorXi::Constant(model.num_vertices(), -1);
  if (colors == "parts") {
    for (const auto& [name, ids] : model.parts) {
      int label = 0;
      try {
        label = model.joint_index(name);
      } catch (const Error&) {
        label = model.num_joints() + static_cast<int>(std::distance(model.parts.begin(), model.parts.find(name)));
      }
      for (int v : ids) labels(v) = label;
    }
  } else {
    if (model.muscle_labels.size() != model.num_vertices())
      throw Error("--colors muscles: the model has no muscle labels");
    labels = model.muscle_labels;
  }
  return labels.head(vertex_count);
}

model::Params params_with_betas(const model::BodyModel& model, const std::vector<double>& betas) {
  model::Params params = model::Params::zero(model);
  if (static_cast<int>(betas.size()) > model.num_betas()) {
    throw Error("--betas: " + std::to_string(betas.size()) + " values, the model has " +
                std::to_string(model.num_betas()) + " betas");
  }
  for (size_t b = 0; b < betas.size(); ++b) params.betas(b) = betas[b];
  return params;
}

// Applies the --pose rotations to `params`.
void apply_poses(const model::BodyModel& model, const std::vector<std::string>& poses, model::Params& params) {
  for (const std::string& pose : poses) {
    const size_t equals = pose.find('=');
    if (equals == std::string::npos) throw UsageError("--pose: expected JOINT=rx,ry,rz (degrees), got '" + pose + "'");
    const int joint = model.joint_index(pose.substr(0, equals));
    const std::vector<double> angles = parse_numbers(pose.substr(equals + 1), "--pose");
    if (angles.size() != 3)
      throw UsageError("--pose: expected three angles (degrees) for joint '" + pose.substr(0, equals) + "'");
    const Eigen::Vector3d axis_angle = Eigen::Vector3d(angles[0], angles[1], angles[2]) * M_PI / 180.0;
    if (joint == 0)
      params.global_orient = axis_angle;
    else
      params.body_pose.row(joint - 1) = axis_angle.transpose();
  }
}

void run_render(const RenderFlags& flags) {
  tools::check_png_extension(flags.out);
  std::vector<std::string> inputs = flags.meshes;
  inputs.insert(inputs.end(), flags.params.begin(), flags.params.end());
  inputs.push_back(flags.model.path);
  check_outputs(inputs, {{flags.out, ""}});
  if (flags.colors != "none" && flags.colors != "parts" && flags.colors != "muscles") {
    throw UsageError("--colors: expected parts, muscles or none, got '" + flags.colors + "'");
  }
  std::vector<tools::ViewName> views;
  for (const std::string& name : split(flags.views, ','))
    views.push_back(usage_checked([&] { return tools::parse_view_name(name); }));
  if (views.empty()) throw UsageError("--view: no view given");

  // Each scene is one row of tiles.
  std::vector<std::vector<tools::RenderMesh>> scenes;
  const bool needs_model = flags.meshes.empty() || flags.colors != "none";
  model::BodyModel model;
  if (needs_model) model = load_model_flag(flags.model);
  if (!flags.meshes.empty()) {
    std::vector<tools::RenderMesh> scene;
    for (size_t i = 0; i < flags.meshes.size(); ++i) {
      const model::TriangleMesh mesh = model::read_mesh(flags.meshes[i], flags.units);
      tools::RenderMesh drawn;
      drawn.vertices = mesh.vertices;
      drawn.faces = mesh.faces;
      if (flags.colors != "none") {
        const int V = mesh.num_vertices();
        if (V != model.num_vertices() && V != model.low_res_vertex_count) {
          throw file_error(flags.meshes[i], "--colors " + flags.colors + ": the mesh has " + std::to_string(V) +
                                                " vertices, the model " + std::to_string(model.num_vertices()) +
                                                " (or " + std::to_string(model.low_res_vertex_count) +
                                                " at low resolution)");
        }
        drawn.vertex_colors = tools::category_colors(color_labels(model, flags.colors, V));
      } else if (mesh.has_colors()) {
        drawn.vertex_colors = mesh.colors.cast<double>() / 255.0;
      } else if (flags.meshes.size() > 1) {
        drawn.color = tools::category_color(static_cast<int>(i));
      }
      scene.push_back(std::move(drawn));
    }
    scenes.push_back(std::move(scene));
  } else {
    std::vector<model::Params> instances;
    for (const std::string& path : flags.params) instances.push_back(model::read_params(path, model));
    for (const std::string& betas : flags.betas)
      instances.push_back(params_with_betas(model, parse_numbers(betas, "--betas")));
    if (flags.random_shapes > 0) {
      std::mt19937 random(flags.seed);
      std::normal_distribution<double> normal;
      const int count = flags.random_betas > 0 ? std::min(flags.random_betas, model.num_betas()) : model.num_betas();
      for (int n = 0; n < flags.random_shapes; ++n) {
        std::vector<double> betas(count);
        for (double& beta : betas) beta = normal(random);
        instances.push_back(params_with_betas(model, betas));
      }
    }
    if (instances.empty()) instances.push_back(model::Params::zero(model));
    model::EvaluateOptions options;
    options.resolution = flags.low_res ? model::Resolution::Low : model::Resolution::Full;
    options.correctives = flags.no_muscles ? model::PoseCorrectives::None : model::PoseCorrectives::Auto;
    for (model::Params& params : instances) {
      apply_poses(model, flags.poses, params);
      tools::RenderMesh drawn;
      drawn.vertices = model::evaluate(model, params, options).vertices;
      drawn.faces = model::faces_of(model, options.resolution);
      if (flags.colors != "none") {
        drawn.vertex_colors =
            tools::category_colors(color_labels(model, flags.colors, static_cast<int>(drawn.vertices.rows())));
      }
      scenes.push_back({std::move(drawn)});
    }
  }

  tools::RenderOptions options;
  options.width = flags.width;
  options.height = flags.height;
  Eigen::AlignedBox3d all_scenes;
  if (flags.same_scale) {
    for (const auto& scene : scenes)
      for (const tools::RenderMesh& mesh : scene)
        for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) all_scenes.extend(mesh.vertices.row(v).transpose());
  }
  std::vector<tools::RgbImage> tiles;
  for (const auto& scene : scenes) {
    for (tools::ViewName view : views) {
      options.view = view;
      if (flags.same_scale) {
        options.camera =
            tools::camera_for_view(view, all_scenes, static_cast<double>(flags.width) / flags.height, options.margin);
      }
      tiles.push_back(tools::render_meshes(scene, options));
    }
  }
  const int columns = flags.columns > 0 ? flags.columns : static_cast<int>(views.size());
  tools::write_png(flags.out, tiles.size() == 1 ? tiles.front() : tools::tile_images(tiles, columns));
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* command =
      app.add_subcommand("render", "Draw meshes or model instances into a PNG image (software rasteriser)");
  command->add_option("meshes", flags->meshes, "Meshes (PLY, OBJ, OFF) drawn together; none: draw the model");
  command->add_option("--out", flags->out, "Output PNG path")->required();
  command->add_option("--view", flags->views, "Comma-separated views: side, front, top, three-quarter (default side)");
  command->add_option("--width", flags->width, "Width of one view in pixels (default 800)");
  command->add_option("--height", flags->height, "Height of one view in pixels (default 600)");
  command->add_option("--columns", flags->columns, "Tiles per row of the grid (default: one row per instance)");
  command->add_option("--colors", flags->colors, "Per-vertex colours from the model: parts, muscles or none (default)");
  add_model_flag(*command, flags->model);
  add_units_flag(*command, flags->units);
  command->add_option("--params", flags->params, "Parameter JSON files (smplx names), one instance each; repeatable");
  command->add_option("--betas", flags->betas, "Comma-separated betas of one instance; repeat for several instances");
  command->add_option("--pose", flags->poses,
                      "JOINT=rx,ry,rz axis-angle in degrees (repeatable; the root joint sets global_orient)");
  command->add_option("--random-shapes", flags->random_shapes, "Add this many instances with betas drawn from N(0, 1)");
  command->add_option("--random-betas", flags->random_betas,
                      "How many leading betas --random-shapes draws (default all)");
  command->add_option("--seed", flags->seed, "Seed of --random-shapes (default 1)");
  command->add_flag("--low-res", flags->low_res, "Draw model instances at the low resolution");
  command->add_flag("--no-muscles", flags->no_muscles, "Draw model instances without pose correctives");
  command->add_flag("--same-scale", flags->same_scale,
                    "Frame every tile of a view with one camera fitted to all instances, so sizes compare (default: "
                    "each tile fitted to its own instance)");
  command->callback([flags] { run_render(*flags); });
}

}  // namespace varen::cli
