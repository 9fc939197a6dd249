#pragma once
// Vertex error of a fit against ground truth of the same topology: the distance between each
// fitted vertex and the same vertex of the true mesh, over the vertices that are not in the
// excluded parts (the registration targets leave out the ears and the tail; the shipped list is
// share/configs/vertex_error.json, keyed by part NAME). Units: input metres, output millimetres.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/registration/fit_metrics.h"

namespace varen::registration {

// Which parts the vertex error leaves out.
struct VertexErrorConfig {
  std::string source;                       // File it came from (for messages); empty when built in code.
  std::vector<std::string> excluded_parts;  // BodyModel::parts names; each part is its own vertices only.
};

// Reads { "excluded_parts": ["LEar", ...], "description": "..." }. Throws varen::Error naming `path`
// and the key for invalid JSON or a repeated key (json_config.h), an unknown key, or a name that is
// neither a part of `model` nor VAREN's; a VAREN part the model lacks is left out
// (model/io/config_names.h).
VertexErrorConfig read_vertex_error_config(const std::string& path, const model::BodyModel& model);

// share/configs/vertex_error.json in the source tree.
std::string shipped_vertex_error_config_path();

// Sorted ids of the vertices of `model` (full resolution) outside the parts `excluded_parts`.
// Throws varen::Error naming the part and listing the known ones when a name is not a part.
std::vector<int> vertices_outside_parts(const model::BodyModel& model, const std::vector<std::string>& excluded_parts);

// |fitted.row(v) - truth.row(v)| over the rows `vertices` (all rows when empty), in millimetres.
// `fitted` and `truth` are V x 3 in metres in the same frame. Throws varen::Error when the row
// counts differ or a vertex id is out of range.
DistanceStats vertex_error(const Eigen::MatrixX3d& fitted, const Eigen::MatrixX3d& truth,
                           const std::vector<int>& vertices = {});

// The full-resolution mesh posed by `fitted` (with `correctives`) against `truth` (V x 3, metres),
// leaving out config.excluded_parts.
DistanceStats vertex_error(const model::BodyModel& model, const model::Params& fitted, const Eigen::MatrixX3d& truth,
                           const VertexErrorConfig& config,
                           model::PoseCorrectives correctives = model::PoseCorrectives::Auto);

}  // namespace varen::registration
