#include "varen/registration/landmark_placement.h"

#include <cmath>

#include "varen/model/error.h"

namespace varen::registration {

std::map<std::string, PlacedLandmark> place_landmarks(const model::BodyModel& model, const Eigen::MatrixX3d& vertices,
                                                      const Landmarks& annotations,
                                                      const LandmarkPlacementOptions& options) {
  if (!(options.max_annotation_distance_mm > 0.0))
    throw Error("landmark placement: max_annotation_distance_mm must be > 0, got " +
                std::to_string(options.max_annotation_distance_mm));
  if (vertices.rows() != model.num_vertices())
    throw Error("landmark placement: the fitted mesh has " + std::to_string(vertices.rows()) + " vertices, model '" +
                model.name + "' has " + std::to_string(model.num_vertices()));
  if (!vertices.allFinite()) throw Error("landmark placement: the fitted mesh holds a NaN or infinite coordinate");
  const int candidates = model.low_res_vertex_count > 0 ? model.low_res_vertex_count : model.num_vertices();
  const auto prefix = vertices.topRows(candidates);
  std::map<std::string, PlacedLandmark> placed;
  for (const auto& [name, annotation] : annotations) {
    PlacedLandmark landmark;
    landmark.model_vertex = model.landmark_vertex(name);
    landmark.model_vertex_distance_mm = 1e3 * (vertices.row(landmark.model_vertex).transpose() - annotation).norm();
    Eigen::Index nearest = 0;
    const double squared = (prefix.rowwise() - annotation.transpose()).rowwise().squaredNorm().minCoeff(&nearest);
    const double nearest_mm = 1e3 * std::sqrt(squared);
    const bool on_surface = nearest_mm <= options.max_annotation_distance_mm;
    landmark.vertex = on_surface ? static_cast<int>(nearest) : landmark.model_vertex;
    landmark.annotation_distance_mm = on_surface ? nearest_mm : landmark.model_vertex_distance_mm;
    placed[name] = landmark;
  }
  return placed;
}

std::map<std::string, int> placed_landmark_vertices(const model::BodyModel& model, const Eigen::MatrixX3d& vertices,
                                                    const Landmarks& annotations,
                                                    const LandmarkPlacementOptions& options) {
  std::map<std::string, int> landmarks = model.landmarks;
  for (const auto& [name, placed] : place_landmarks(model, vertices, annotations, options))
    landmarks[name] = placed.vertex;
  return landmarks;
}

}  // namespace varen::registration
