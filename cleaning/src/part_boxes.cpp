#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <set>

#include "varen/cleaning/box_postclean.h"
#include "varen/model/error.h"
#include "varen/model/io/config_names.h"

namespace varen::cleaning {

bool OrientedBox::contains(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d local = axes.transpose() * (point - center);
  return (local.array().abs() <= half_extents.array()).all();
}

namespace {

// The group's vertices present in a mesh of `vertex_count` vertices (the low-resolution mesh is
// the vertex prefix, so a part keeps its ids below the count); a VAREN part the model lacks adds
// none (config_names.h).
std::vector<int> group_vertices(const BoxGroup& group, const model::BodyModel& model, int vertex_count,
                                const std::string& source) {
  std::vector<int> vertices;
  for (const std::string& part : group.parts) {
    const std::vector<int>* ids = model::config_part(model, part, source, "groups." + group.name);
    if (ids == nullptr) continue;
    for (int v : *ids)
      if (v < vertex_count) vertices.push_back(v);
  }
  return vertices;
}

// The box of `points` along their principal axes, grown by `margin` on every side. The principal
// axes of a limb segment or a head are close to the minimum-volume box's; the margin, not the
// last millimetres of fit, decides what the box holds.
OrientedBox principal_box(const std::string& name, const Eigen::MatrixX3d& points, double margin) {
  OrientedBox box;
  box.name = name;
  const Eigen::RowVector3d mean = points.colwise().mean();
  const Eigen::MatrixX3d centred = points.rowwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(centred.transpose() * centred);
  // Eigen sorts eigenvalues ascending; the longest axis goes first, and a right-handed frame.
  box.axes.col(0) = solver.eigenvectors().col(2);
  box.axes.col(1) = solver.eigenvectors().col(1);
  box.axes.col(2) = box.axes.col(0).cross(box.axes.col(1));
  const Eigen::MatrixX3d local = centred * box.axes;
  const Eigen::RowVector3d low = local.colwise().minCoeff();
  const Eigen::RowVector3d high = local.colwise().maxCoeff();
  box.center = mean.transpose() + box.axes * (0.5 * (low + high)).transpose();
  box.half_extents = (0.5 * (high - low)).transpose().array() + margin;
  return box;
}

}  // namespace

std::vector<OrientedBox> part_boxes(const model::TriangleMesh& registration, const model::BodyModel& model,
                                    const PostcleanOptions& options) {
  const std::string& source = options.registration_source;
  const int vertex_count = registration.num_vertices();
  if (vertex_count != model.num_vertices() && vertex_count != model.low_res_vertex_count)
    throw file_error(source, "the registration has " + std::to_string(vertex_count) + " vertices; model '" +
                                 model.name + "' has " + std::to_string(model.num_vertices()) +
                                 " (full resolution) and " + std::to_string(model.low_res_vertex_count) +
                                 " (low resolution): is it a registration with this model?");
  if (options.groups.empty()) throw file_error(source, "no box groups given (see share/configs/postclean.json)");
  const std::string& groups_source = options.groups_source.empty() ? source : options.groups_source;
  std::vector<BoxGroup> groups;
  std::set<std::string> grouped;
  for (const BoxGroup& group : options.groups) {
    BoxGroup present{group.name, model::config_parts(model, group.parts, groups_source, "groups." + group.name)};
    grouped.insert(present.parts.begin(), present.parts.end());
    if (!present.parts.empty()) groups.push_back(std::move(present));
  }
  for (const auto& [part, ids] : model.parts)
    if (!ids.empty() && grouped.count(part) == 0) groups.push_back({part, {part}});

  // A model without parts (an SMPL-family pickle with none): one box around the whole mesh.
  if (groups.empty()) return {principal_box("whole", registration.vertices, options.margin)};

  std::vector<OrientedBox> boxes;
  boxes.reserve(groups.size());
  for (const BoxGroup& group : groups) {
    const std::vector<int> ids = group_vertices(group, model, vertex_count, groups_source);
    if (ids.empty())
      throw key_error(
          groups_source, "groups." + group.name,
          "no vertex of the group's parts at this mesh's resolution (" + std::to_string(vertex_count) + " vertices)");
    Eigen::MatrixX3d points(static_cast<Eigen::Index>(ids.size()), 3);
    for (std::size_t i = 0; i < ids.size(); ++i)
      points.row(static_cast<Eigen::Index>(i)) = registration.vertices.row(ids[i]);
    boxes.push_back(principal_box(group.name, points, options.margin));
  }
  return boxes;
}

}  // namespace varen::cleaning
