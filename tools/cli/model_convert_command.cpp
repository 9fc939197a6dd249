// `varen model convert PATH --out OUT [--layout npz|varen|pkl]`: reads a model in any supported
// layout (the official VAREN download folder, an SMPL-family .pkl, our .npz) and writes it as
//   npz    the toolkit's own archive, with the muscle vertex lists stored explicitly so no later
//          reader needs to reproduce CPython's set order again;
//   varen  the official VAREN download folder (VAREN.pkl + varen.pth), for the public Python code;
//   pkl    one SMPL-family pickle (hSMAL-like, no muscle deformer).

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/official_model_writer.h"
#include "varen/model/model_frame.h"

namespace varen::cli {
namespace {

struct ConvertFlags {
  ModelFlags model;
  std::string out;
  std::string layout = "npz";
  std::string out_axes;  // Empty: the input's own frame.
};

// What the official layouts have no key for, so the user knows what a round trip loses.
// `name_read_back` is the name a reader gives the written model.
std::string not_carried(const model::BodyModel& model, const std::string& name_read_back) {
  std::string list;
  auto add = [&list](const std::string& item) { list += (list.empty() ? "" : ", ") + item; };
  if (model.name != name_read_back) add("the name '" + model.name + "' (read back as '" + name_read_back + "')");
  if (!model.landmarks.empty()) add(std::to_string(model.landmarks.size()) + " landmarks");
  if (!model.fixed_vertices.empty()) add(std::to_string(model.fixed_vertices.size()) + " fixed vertices");
  if (model.low_res_vertex_count < model.num_vertices())
    add("the low-resolution prefix (" + std::to_string(model.low_res_vertex_count) + " vertices, " +
        std::to_string(model.faces_low.rows()) + " faces)");
  return list.empty() ? "nothing" : list;
}

void convert(const ConvertFlags& flags) {
  const bool folder = flags.layout == "varen";
  const std::vector<std::string> inputs = {flags.model.path, flags.model.landmark_definitions};
  if (folder) {
    check_outputs(inputs, {{flags.out, ""}, {flags.out + "/VAREN.pkl", ""}, {flags.out + "/varen.pth", ""}});
    check_input_outside_output_folder(flags.model.path, flags.out);
  } else {
    check_outputs(inputs, {{flags.out, ""}});
  }
  model::BodyModel body_model = load_model_flag(flags.model);
  // Every writer writes the model in its own frame, so naming another one is all it takes.
  if (!flags.out_axes.empty())
    body_model.own_to_canonical = model::canonical_rotation(model::parse_model_axes(flags.out_axes, "--out-axes"));
  if (flags.layout == "npz")
    model::save_model_npz(body_model, flags.out);
  else if (folder)
    model::save_varen_download(body_model, flags.out);
  else
    model::save_smpl_pickle(body_model, flags.out);
  std::cout << "wrote " << flags.out << (folder ? " (VAREN.pkl, varen.pth)" : "") << ": " << body_model.name << ", "
            << body_model.num_vertices() << " vertices, " << body_model.num_joints() << " joints, "
            << body_model.num_betas() << " betas, ";
  if (body_model.has_muscles())
    std::cout << body_model.muscles->num_muscles() << " muscles";
  else
    std::cout << (body_model.has_pose_blend_shapes() ? "pose blend shapes" : "no pose correctives");
  std::cout << "\n";
  if (flags.layout != "npz")
    std::cout << "not kept by this layout: "
              << not_carried(body_model, folder ? "VAREN" : std::filesystem::path(flags.out).stem().string()) << "\n";
}

}  // namespace

void add_model_convert_command(CLI::App& model_group) {
  CLI::App* command = model_group.add_subcommand(
      "convert",
      "Convert a model (VAREN download folder, .pkl or .npz) to the toolkit's .npz archive or an official layout");
  auto flags = std::make_shared<ConvertFlags>();
  command->add_option("PATH", flags->model.path, "Model to read: a folder with VAREN.pkl + varen.pth, a .pkl or a .npz")
      ->required();
  add_model_preparation_flags(*command, flags->model);
  command
      ->add_option("--out", flags->out,
                   "What to write, atomically: the .npz archive, the VAREN download folder, or the .pkl")
      ->required();
  command
      ->add_option("--layout", flags->layout,
                   "npz: the toolkit's archive; varen: the official VAREN folder (VAREN.pkl + varen.pth); pkl: one "
                   "SMPL-family pickle without muscles")
      ->check(CLI::IsMember({"npz", "varen", "pkl"}))
      ->default_val("npz");
  command->add_option("--out-axes", flags->out_axes,
                      "Frame of the written model, e.g. x-forward,z-up (VAREN's); default: the input's own frame");
  command->callback([flags] { convert(*flags); });
}

}  // namespace varen::cli
