#pragma once
// Output trees of `varen register` built from known meshes, for the evaluation and report tests:
// the registration, the scan and metrics.json of each frame are written where the batch layout
// puts them (tools/batch/include/varen/tools/batch/run_outputs.h), so a test knows every answer in advance.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "varen/model/mesh.h"

namespace varen::testing {

// A fresh folder under the system temporary directory, removed with its contents at the end.
class BatchOutTree {
 public:
  BatchOutTree();
  ~BatchOutTree();
  BatchOutTree(const BatchOutTree&) = delete;
  BatchOutTree& operator=(const BatchOutTree&) = delete;

  const std::filesystem::path& root() const { return root_; }
  std::string path(const std::string& relative) const { return (root_ / relative).string(); }

  // Writes OUT/<horse>/sequences/<sequence>/<frame>/ (OUT/<horse>/prototype/ when `sequence` is
  // empty): `registration` as `mesh_file` (model.ply or refined.ply), `scan` (N x 3, metres) as
  // scan.ply, and metrics.json with `status`, `reason` and `flags` (as {"name", "reason"} objects,
  // the way `varen register` writes them). Returns the frame folder.
  std::string write_frame(const std::string& horse, const std::string& sequence, const std::string& frame,
                          const model::TriangleMesh& registration, const Eigen::MatrixX3d& scan,
                          const std::string& status = "ok", const std::string& reason = "",
                          const std::vector<std::string>& flags = {}, const std::string& mesh_file = "model.ply") const;

 private:
  std::filesystem::path root_;
};

// `mesh` with every vertex moved `distance` metres along its area-weighted vertex normal.
model::TriangleMesh offset_along_normals(const model::TriangleMesh& mesh, double distance);

struct CommandRun {
  int status = -1;     // Exit status.
  std::string output;  // stdout and stderr together.
};

// Runs the built `varen` CLI (VAREN_BINARY_DIR/varen) with `arguments` (shell syntax).
CommandRun run_varen(const std::string& arguments);

}  // namespace varen::testing
