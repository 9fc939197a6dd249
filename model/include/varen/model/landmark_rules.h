#pragma once
// Landmarks defined by rule, so that one definition serves every model with VAREN's part and
// joint names (the official VAREN ships no landmarks; share/configs/landmarks.json, schema in
// docs/FORMATS.md "Landmark definitions"). A rule picks one vertex of the low-resolution prefix
// (so the landmark exists at both resolutions) of the model in the canonical frame (x forward,
// y up, z right; model_frame.h), in the rest pose:
//   extreme: the vertex of `parts` furthest along a direction given in forward / up / right;
//   near:    the vertex of `parts` nearest a point given as a weighted mean of rest joints plus an
//            offset (metres) along forward / up / right;
//   vertex:  an explicit vertex id per model name (a rule that does not name the model does not
//            apply to it).

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::model {

struct LandmarkRule {
  enum class Kind { Extreme, Near, Vertex };
  std::string name;
  Kind kind = Kind::Extreme;
  std::vector<std::string> parts;                  // Candidate parts; empty: every prefix vertex.
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // Extreme: canonical direction (unit).
  std::vector<std::pair<std::string, double>> joints;   // Near: joint name and weight (weights sum to 1).
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();     // Near: canonical offset from the joints' mean (metres).
  std::map<std::string, int> vertices;                  // Vertex: model name -> vertex id.
};

// Where a resolved landmark came from.
enum class LandmarkOrigin { Model, Rule };

struct ResolvedLandmark {
  int vertex = -1;
  LandmarkOrigin origin = LandmarkOrigin::Model;
};

struct LandmarkResolution {
  std::map<std::string, ResolvedLandmark> landmarks;  // Every landmark of the model after resolution.
  // Rules that do not apply to the model (a part or joint it lacks, a vertex rule without its
  // model's name), one line each: "key 'landmarks.<name>': <why>".
  std::vector<std::string> skipped;
};

// The vertex `rule` picks on `model`; throws varen::Error naming `source` and the landmark when
// the rule names a part or joint the model lacks, a vertex outside the model, no model name of
// a vertex rule, or a part with no low-resolution vertex.
int resolve_landmark_rule(const BodyModel& model, const LandmarkRule& rule, const std::string& source);

// The model's own landmarks plus the landmarks of `rules` the model lacks (`override_model`:
// the rules replace the model's own of the same name, as for a user's edited definitions).
// Rules that cannot apply are listed in `skipped`, not thrown.
LandmarkResolution resolve_landmarks(const BodyModel& model, const std::vector<LandmarkRule>& rules,
                                     bool override_model, const std::string& source);

}  // namespace varen::model
