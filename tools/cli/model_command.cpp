// `varen model info | eval | export`: look at a body model, pose it, convert it.

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/float_range.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/params_io.h"

namespace varen::cli {
namespace {

using nlohmann::json;

json model_summary(const model::BodyModel& body, const std::string& path) {
  json joints = json::array();
  for (int j = 0; j < body.num_joints(); ++j) {
    const int parent = body.parents[static_cast<size_t>(j)];
    joints.push_back({{"index", j},
                      {"name", body.joint_names[static_cast<size_t>(j)]},
                      {"parent", parent < 0 ? json(nullptr) : json(parent)}});
  }
  json parts = json::object();
  for (const auto& [name, vertices] : body.parts) parts[name] = vertices.size();
  json landmarks = json::array();
  for (const auto& entry : body.landmarks) landmarks.push_back(entry.first);
  return {
      {"name", body.name},
      {"path", path},
      {"vertices", body.num_vertices()},
      {"faces", body.faces.rows()},
      {"low_res", {{"vertices", body.low_res_vertex_count}, {"faces", body.faces_low.rows()}}},
      {"joints", joints},
      {"betas", body.num_betas()},
      {"landmarks", landmarks},
      {"parts", parts},
      {"muscles", body.has_muscles() ? body.muscles->num_muscles() : 0},
      {"correctives", {{"pose_blend_shapes", body.has_pose_blend_shapes()}, {"muscle_deformer", body.has_muscles()}}}};
}

void add_info_command(CLI::App& group) {
  auto model_path = std::make_shared<std::string>();
  CLI::App* info = group.add_subcommand(
      "info", "Print a JSON summary of the model: counts, joints, betas, landmarks, parts, correctives");
  add_model_flag(*info, *model_path);
  info->callback([model_path] {
    const std::string path = model::resolve_model_path(*model_path);
    std::cout << model_summary(model::load_model(path), path).dump(2) << "\n";
  });
}

struct EvalFlags {
  std::string model_path, params_path, out_path;
  bool low_res = false, no_muscles = false;
};

void add_eval_command(CLI::App& group) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* eval =
      group.add_subcommand("eval", "Pose and shape the model with a params.json and write the mesh (PLY, OBJ or OFF)");
  add_model_flag(*eval, flags->model_path);
  eval->add_option("--params", flags->params_path, "Parameters (JSON with betas, global_orient, transl, body_pose)")
      ->required();
  eval->add_option("--out", flags->out_path, "Output mesh: .ply (binary), .obj or .off")->required();
  eval->add_flag("--low-res", flags->low_res, "Evaluate the low-resolution vertex prefix with its faces");
  eval->add_flag("--no-muscles", flags->no_muscles,
                 "Skip the muscle deformer (pose blend shapes are used instead when the model has them)");
  eval->callback([flags] {
    model::check_mesh_extension(flags->out_path);
    check_outputs({flags->params_path, flags->model_path}, {{flags->out_path, ""}});
    const model::BodyModel body = load_model_flag(flags->model_path);
    const model::Params params = model::read_params(flags->params_path, body);
    model::EvaluateOptions options;
    options.resolution = flags->low_res ? model::Resolution::Low : model::Resolution::Full;
    if (flags->no_muscles)
      options.correctives =
          body.has_pose_blend_shapes() ? model::PoseCorrectives::PoseBlendShapes : model::PoseCorrectives::None;
    model::TriangleMesh mesh;
    mesh.faces = model::faces_of(body, options.resolution);
    mesh.vertices = model::evaluate(body, params, options).vertices;
    const Eigen::Index bad = model::first_row_outside_float(mesh.vertices);
    if (bad >= 0)
      throw file_error(flags->params_path, "the parameters produce non-finite vertices (vertex " + std::to_string(bad) +
                                               " is NaN, infinite or beyond the float range)");
    model::write_mesh(flags->out_path, mesh);
  });
}

struct ExportFlags {
  std::string model_path, out_path;
  bool no_muscles = false;
};

void add_export_command(CLI::App& group) {
  auto flags = std::make_shared<ExportFlags>();
  CLI::App* exporter = group.add_subcommand("export", "Write the model as the toolkit's own .npz archive");
  add_model_flag(*exporter, flags->model_path);
  exporter->add_option("--out", flags->out_path, "Output archive (.npz)")->required();
  // A model that fits without pose-dependent deformations: the training registrations of `varen learn`
  // then leave the deformation in the refined meshes, for the learner to find.
  exporter->add_flag("--no-muscles", flags->no_muscles,
                     "Leave the muscle deformer out (the muscle_labels stay): a model without pose-dependent "
                     "deformations when it has no posedirs");
  exporter->callback([flags] {
    check_outputs({flags->model_path}, {{flags->out_path, ""}});
    model::BodyModel body = load_model_flag(flags->model_path);
    if (flags->no_muscles) body.muscles.reset();
    model::save_model_npz(body, flags->out_path);
  });
}

}  // namespace

CLI::App& add_model_command(CLI::App& app) {
  CLI::App* group = app.add_subcommand("model", "Inspect, evaluate and export body models");
  group->require_subcommand(1);
  add_info_command(*group);
  add_eval_command(*group);
  add_export_command(*group);
  return *group;
}

}  // namespace varen::cli
