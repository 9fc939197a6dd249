#include "support/batch_out_tree.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/registration/correspondences.h"

namespace varen::testing {

BatchOutTree::BatchOutTree() {
  static std::atomic<int> counter{0};
  root_ = std::filesystem::temp_directory_path() /
          ("varen-batch-out-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(root_);
  std::filesystem::create_directories(root_);
}

BatchOutTree::~BatchOutTree() {
  std::error_code ignored;
  std::filesystem::remove_all(root_, ignored);
}

std::string BatchOutTree::write_frame(const std::string& horse, const std::string& sequence, const std::string& frame,
                                      const model::TriangleMesh& registration, const Eigen::MatrixX3d& scan,
                                      const std::string& status, const std::string& reason,
                                      const std::vector<std::string>& flags, const std::string& mesh_file) const {
  const std::filesystem::path dir =
      sequence.empty() ? root_ / horse / "prototype" : root_ / horse / "sequences" / sequence / frame;
  std::filesystem::create_directories(dir);
  model::write_mesh_ply((dir / mesh_file).string(), registration);
  model::PointCloud cloud;
  cloud.points = scan;
  cleaning::write_point_cloud_ply((dir / "scan.ply").string(), cloud);
  nlohmann::json flag_objects = nlohmann::json::array();
  for (const std::string& flag : flags) flag_objects.push_back({{"name", flag}, {"reason", "raised by the test"}});
  const nlohmann::json metrics = {{"status", status}, {"reason", reason}, {"flags", flag_objects}};
  write_file_atomically((dir / "metrics.json").string(), metrics.dump(2));
  return dir.string();
}

model::TriangleMesh offset_along_normals(const model::TriangleMesh& mesh, double distance) {
  model::TriangleMesh moved = mesh;
  moved.vertices += distance * registration::vertex_normals(mesh.vertices, mesh.faces);
  return moved;
}

CommandRun run_varen(const std::string& arguments) {
  CommandRun run;
  const std::string command = std::string(VAREN_BINARY_DIR) + "/varen " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) run.output += buffer;
  run.status = WEXITSTATUS(pclose(pipe));
  return run;
}

}  // namespace varen::testing
