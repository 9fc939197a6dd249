// `varen model convert PATH --out model.npz`: reads a model in any supported layout (the
// official VAREN download folder, an SMPL-family .pkl, our .npz) and writes the toolkit's own
// archive, with the muscle vertex lists stored explicitly so no later reader needs to
// reproduce CPython's set order again.

#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/model/io/model_files.h"

namespace varen::cli {

void add_model_convert_command(CLI::App& model_group) {
  CLI::App* command = model_group.add_subcommand(
      "convert", "Convert a model (VAREN download folder, .pkl or .npz) to the toolkit's .npz archive");
  auto flags = std::make_shared<ModelFlags>();
  auto out = std::make_shared<std::string>();
  command->add_option("PATH", flags->path, "Model to read: a folder with VAREN.pkl + varen.pth, a .pkl or a .npz")
      ->required();
  add_model_preparation_flags(*command, *flags);
  command->add_option("--out", *out, "Archive to write (.npz); written atomically")->required();
  command->callback([flags, out] {
    check_outputs({flags->path, flags->landmark_definitions}, {{*out, ""}});
    const model::BodyModel body_model = load_model_flag(*flags);
    model::save_model_npz(body_model, *out);
    std::cout << "wrote " << *out << ": " << body_model.name << ", " << body_model.num_vertices() << " vertices, "
              << body_model.num_joints() << " joints, " << body_model.num_betas() << " betas, ";
    if (body_model.has_muscles())
      std::cout << body_model.muscles->num_muscles() << " muscles";
    else
      std::cout << (body_model.has_pose_blend_shapes() ? "pose blend shapes" : "no pose correctives");
    std::cout << "\n";
  });
}

}  // namespace varen::cli
