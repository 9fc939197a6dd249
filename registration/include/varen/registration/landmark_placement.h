#pragma once
// Where one horse's landmarks lie on the model's mesh. A model defines each landmark as one
// vertex (BodyModel::landmarks), chosen on its own anatomy. On a horse the shape space does not
// reach, that vertex can end centimetres from the point an annotator clicks (on the foreign
// benchmark the buttock point 11 cm, the eyes and nose 5-8 cm), even where the surface is right:
// the horse's point of buttock is elsewhere on the surface than the model's. Tracked frames then
// pull a landmark vertex towards a point of the horse that is not that vertex, and bend the fit
// (docs/BENCHMARKS.md, "Landmarks placed on the personal shape"). The prototype fit, with its
// personal shape, is that horse's surface to a few millimetres, so the vertex nearest each
// prototype annotation on it is where that landmark lies on this horse.

#include <Eigen/Core>
#include <map>
#include <string>

#include "varen/model/body_model.h"
#include "varen/registration/landmarks.h"

namespace varen::registration {

struct LandmarkPlacementOptions {
  // An annotation farther than this from every candidate vertex is not on the fitted surface (an
  // annotation of a hidden point, or a fit that missed the part): that landmark keeps the model's
  // vertex. Millimetres, > 0.
  double max_annotation_distance_mm = 40.0;
};

struct PlacedLandmark {
  int model_vertex = -1;                  // BodyModel::landmarks' vertex.
  int vertex = -1;                        // The placed vertex (== model_vertex when kept).
  double model_vertex_distance_mm = 0.0;  // |annotation - model_vertex| on the fitted mesh.
  double annotation_distance_mm = 0.0;    // |annotation - vertex| on the fitted mesh.
};

// For each annotated landmark, the vertex of the low-resolution prefix (so the landmark exists
// at both resolutions, as BodyModel::landmarks requires) of `vertices` nearest its annotation.
// `vertices`: the fitted mesh, V x 3, metres, in the annotations' frame. Names not annotated are
// left out. Throws varen::Error when `vertices` is not V x 3 or not finite, when a name is not a
// landmark of `model`, or when max_annotation_distance_mm is not > 0.
std::map<std::string, PlacedLandmark> place_landmarks(const model::BodyModel& model, const Eigen::MatrixX3d& vertices,
                                                      const Landmarks& annotations,
                                                      const LandmarkPlacementOptions& options = {});

// The model's landmark vertices (BodyModel::landmarks) with each annotated one replaced by its
// place_landmarks vertex: a horse's own landmark definitions. Throws as place_landmarks.
std::map<std::string, int> placed_landmark_vertices(const model::BodyModel& model, const Eigen::MatrixX3d& vertices,
                                                    const Landmarks& annotations,
                                                    const LandmarkPlacementOptions& options = {});

}  // namespace varen::registration
