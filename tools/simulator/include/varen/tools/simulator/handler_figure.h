#pragma once
// The simulated handler: a person built from capsules standing next to the horse's head or
// shoulder, holding a lead rope whose other end touches the head. In real captures the rope joins
// the handler's and the horse's point clusters; the cleaning step has to cut that bridge.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/model/mesh.h"
#include "varen/tools/geometry/capsule_mesh.h"
#include "varen/tools/simulator/horse_anchors.h"
#include "varen/tools/simulator/synth_random.h"

namespace varen::tools {

struct HandlerOptions {
  // Standing height, drawn uniformly from [min, max] (metres).
  double min_height = 1.6;
  double max_height = 1.9;
  // Horizontal gap between the outermost side of the head (or shoulder) and the handler's body
  // axis, drawn uniformly from [min, max] (metres).
  double min_distance = 0.5;
  double max_distance = 1.0;
  // Probability that the handler stands at the head rather than at the shoulder.
  double head_probability = 0.5;
  // Lead rope diameter (metres) and how far its middle hangs below the straight line, as a
  // fraction of the hand-to-head distance.
  double rope_diameter = 0.02;
  double rope_sag_fraction = 0.15;
  // Smallest clearance between the handler's capsules and the horse's vertices (metres); the
  // handler steps back 5 cm at a time until it holds.
  double min_clearance = 0.05;
};

struct Handler {
  double height = 0;          // Metres.
  std::string stands_at;      // "head" or "shoulder".
  std::string side;           // "left" or "right" of the horse.
  Eigen::Vector3d feet;       // Point on the floor between the feet (world, metres).
  std::vector<Capsule> body;  // Legs, torso, neck, head, arms.
  Eigen::Vector3d hand;       // Centre of the hand holding the rope.
  int rope_vertex = -1;       // Horse vertex the rope is tied to (a head vertex).
  double rope_radius = 0.01;
  double rope_sag_fraction = 0.15;
};

// Places the handler beside `horse` (the frame of a sequence the capture is planned on) on the
// floor plane through `floor_point` with unit normal `up`. The handler stands still for the whole
// sequence, so it must clear the horse in every frame: `sequence` holds those frames, `horse`
// among them (the topology of `horse`); empty means `horse` alone. Throws varen::Error when no placement
// clears them all within 2 m of extra distance.
Handler place_handler(const model::TriangleMesh& horse, const HorseAnchors& anchors, const Eigen::Vector3d& up,
                      const Eigen::Vector3d& floor_point, const HandlerOptions& options, SynthRandom& random,
                      const std::vector<model::TriangleMesh>& sequence = {});

// The handler's body as one closed mesh (union of capsule meshes).
model::TriangleMesh handler_mesh(const Handler& handler);

// Points of the rope from the hand to the tied vertex of `horse` (any frame of the sequence),
// ending one rope radius out along the vertex normal so that the rope touches the head.
std::vector<Eigen::Vector3d> rope_polyline(const Handler& handler, const model::TriangleMesh& horse,
                                           const Eigen::MatrixX3d& horse_normals, const Eigen::Vector3d& up,
                                           int samples = 32);

}  // namespace varen::tools
