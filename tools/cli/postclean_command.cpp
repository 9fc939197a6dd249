// `varen postclean SCAN --registration MESH --out OUT`: box post-cleaning of a registered frame
// (cleaning/box_postclean.h).

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/cleaning/box_postclean.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/cleaning/point_selection.h"
#include "varen/cleaning/postclean_report.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"

namespace varen::cli {

namespace {

struct PostcleanFlags {
  std::string scan;
  std::string registration;
  std::string out;
  std::string report;
  std::string config;
  ModelFlags model;
  model::Units units = model::Units::Auto;
  double margin = -1.0;
  double max_distance = -1.0;
  double max_point_distance = -1.0;
  int threads = 0;
};

// OUT with its extension replaced by ".postclean.json".
std::string default_report_path(const std::string& out) {
  return std::filesystem::path(out).replace_extension(".postclean.json").string();
}

void run_postclean(const PostcleanFlags& flags) {
  const std::string report_path = flags.report.empty() ? default_report_path(flags.out) : flags.report;
  cleaning::check_point_cloud_extension(flags.out);
  check_outputs({flags.scan, flags.registration, flags.config, flags.model.path}, {{flags.out, ""}, {report_path, ""}});
  cleaning::PostcleanOptions options =
      cleaning::read_postclean_config(flags.config.empty() ? cleaning::default_postclean_config_path() : flags.config);
  if (flags.margin >= 0.0) options.margin = flags.margin;
  if (flags.max_distance >= 0.0) options.max_distance_threshold = flags.max_distance;
  if (flags.max_point_distance >= 0.0) options.max_point_distance = flags.max_point_distance;
  options.threads = resolve_threads(flags.threads);
  options.source = flags.scan;
  options.registration_source = flags.registration;
  const model::BodyModel body = load_model_flag(flags.model);
  const model::PointCloud scan = cleaning::read_point_cloud(flags.scan, flags.units);
  const model::TriangleMesh registration = model::read_mesh(flags.registration, model::Units::Metres);
  const cleaning::PostcleanResult result = cleaning::postclean_scan(scan, registration, body, options);

  nlohmann::json report = cleaning::postclean_report(result, options);
  report["input"] = flags.scan;
  report["registration"] = flags.registration;
  report["output"] = flags.out;
  report["model"] = body.name;
  // The report first: a cleaned cloud never exists without the distances that judge it.
  write_file_atomically(report_path, report.dump(2) + "\n");
  cleaning::write_point_cloud(flags.out, cleaning::select_points(scan, result.kept));
  if (result.flagged) std::cerr << "warning: " << flags.scan << ": flagged: " << result.flag_reason << "\n";
  std::cout << flags.scan << " -> " << flags.out << ": " << result.kept.size() << " of " << scan.size() << " points in "
            << result.boxes.size() << " boxes, max scan-to-mesh distance " << result.max_distance << " m"
            << (result.flagged ? " (flagged)" : "") << " (" << result.seconds << " s)\n";
}

}  // namespace

void add_postclean_command(CLI::App& app) {
  auto flags = std::make_shared<PostcleanFlags>();
  CLI::App* command = app.add_subcommand(
      "postclean", "Keep the scan points inside boxes around the registered body parts; flag far points");
  command->add_option("scan", flags->scan, "Scan of the frame (PLY, OBJ, OFF, PCD): raw or cleaned")->required();
  command
      ->add_option(
          "--registration", flags->registration,
          "Registered mesh of the frame (PLY/OBJ/OFF, metres, the model's vertex order, full or low resolution)")
      ->required();
  command->add_option("--out", flags->out, "Output scan (.ply or .pcd) with the points kept")->required();
  command->add_option("--report", flags->report, "JSON report (default: OUT with the extension .postclean.json)");
  command->add_option("--config", flags->config,
                      "Box groups, margin and threshold (default: share/configs/postclean.json)");
  command
      ->add_option("--margin", flags->margin,
                   "Growth of every box on each side in metres (default: the config's, 0.03)")
      ->check(real_number(0.0));
  command
      ->add_option("--max-distance", flags->max_distance,
                   "Flag the frame when a point inside the boxes lies farther than this from the mesh, metres "
                   "(default: the config's)")
      ->check(real_number(0.0));
  command
      ->add_option(
          "--max-point-distance", flags->max_point_distance,
          "Drop the points inside the boxes farther than this from the mesh, metres (default: the config's, no cut; "
          "a cut also drops horse points a poor registration missed)")
      ->check(real_number(0.0));
  add_model_flag(*command, flags->model);
  add_units_flag(*command, flags->units);
  add_threads_flag(*command, flags->threads);
  command->callback([flags] { run_postclean(*flags); });
}

}  // namespace varen::cli
