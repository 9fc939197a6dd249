#include "varen/tools/simulator/handler_figure.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "varen/model/error.h"
#include "varen/model/math_constants.h"

namespace varen::tools {
namespace {

using model::kPi;

// The capsules of a person of `height` standing at `feet`, facing `facing` (unit, horizontal),
// reaching towards `reach_to` with the arm on the side `reach_side` (+1: its own right).
std::vector<Capsule> body_capsules(double h, const Eigen::Vector3d& feet, const Eigen::Vector3d& up,
                                   const Eigen::Vector3d& facing, const Eigen::Vector3d& reach_to, int reach_side,
                                   Eigen::Vector3d& hand) {
  const Eigen::Vector3d lateral = facing.cross(up);  // The person's right.
  auto at = [&](double height_fraction, double lateral_fraction) {
    return Eigen::Vector3d(feet + height_fraction * h * up + lateral_fraction * h * lateral);
  };
  std::vector<Capsule> body;
  for (double side : {-1.0, 1.0}) body.push_back({at(0.045, 0.06 * side), at(0.49, 0.05 * side), 0.04 * h});
  for (double side : {-1.0, 1.0}) body.push_back({at(0.55, 0.045 * side), at(0.77, 0.05 * side), 0.075 * h});
  body.push_back({at(0.80, 0.0), at(0.87, 0.0), 0.03 * h});
  body.push_back({at(0.935, 0.0), at(0.935, 0.0), 0.065 * h});
  const Eigen::Vector3d reach_shoulder = at(0.815, 0.12 * reach_side);
  Eigen::Vector3d toward = reach_to - reach_shoulder;
  toward = toward - toward.dot(up) * up;
  toward = toward.norm() > 0 ? Eigen::Vector3d(toward.normalized()) : facing;
  // Forearm raised in front of the body, hand at about elbow-to-chest height.
  hand = feet + 0.60 * h * up + 0.12 * reach_side * h * lateral + 0.25 * h * toward;
  body.push_back({reach_shoulder, hand, 0.028 * h});
  const Eigen::Vector3d free_shoulder = at(0.815, -0.12 * reach_side);
  body.push_back({free_shoulder, free_shoulder - 0.36 * h * up - 0.03 * reach_side * h * lateral, 0.028 * h});
  return body;
}

bool clears(const std::vector<Capsule>& body, const Eigen::MatrixX3d& vertices, double clearance) {
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
    for (const Capsule& capsule : body) {
      if (capsule.signed_distance(vertices.row(v).transpose()) < clearance) return false;
    }
  }
  return true;
}

}  // namespace

Handler place_handler(const model::TriangleMesh& horse, const HorseAnchors& anchors, const Eigen::Vector3d& up,
                      const Eigen::Vector3d& floor_point, const HandlerOptions& options, SynthRandom& random,
                      const std::vector<model::TriangleMesh>& sequence) {
  Handler handler;
  handler.height = random.uniform(options.min_height, options.max_height);
  const bool at_head = random.uniform() < options.head_probability;
  const double side = random.uniform() < 0.5 ? -1.0 : 1.0;  // -1: the horse's left.
  handler.stands_at = at_head ? "head" : "shoulder";
  handler.side = side < 0 ? "left" : "right";
  const std::vector<int>& target = at_head ? anchors.head : (side < 0 ? anchors.left_shoulder : anchors.right_shoulder);
  Eigen::Vector3d target_center = Eigen::Vector3d::Zero();
  double outermost = -std::numeric_limits<double>::infinity();
  for (int v : target) {
    const Eigen::Vector3d p = horse.vertices.row(v).transpose();
    target_center += p;
    outermost = std::max(outermost, side * anchors.right.dot(p));
  }
  target_center /= static_cast<double>(target.size());
  const double gap = random.uniform(options.min_distance, options.max_distance);
  const double along = random.uniform(-0.2, 0.2);
  const double turn = random.uniform(-30.0, 30.0) * kPi / 180.0;
  const Eigen::Vector3d outward = side * anchors.right;
  const Eigen::Vector3d facing = Eigen::AngleAxisd(turn, up) * Eigen::Vector3d(-outward);
  Eigen::Vector3d head_center = Eigen::Vector3d::Zero();
  for (int v : anchors.head) head_center += horse.vertices.row(v).transpose();
  head_center /= static_cast<double>(anchors.head.size());

  for (double step_back = 0.0; step_back <= 2.0; step_back += 0.05) {
    Eigen::Vector3d feet = target_center + anchors.forward * along;
    feet += (outermost + gap + step_back - outward.dot(feet)) * outward;
    feet -= up.dot(feet - floor_point) * up;  // Onto the floor plane.
    // The arm nearer the horse holds the rope.
    const int reach_side = facing.cross(up).dot(head_center - feet) > 0 ? 1 : -1;
    handler.body = body_capsules(handler.height, feet, up, facing, head_center, reach_side, handler.hand);
    const bool clear = sequence.empty()
                           ? clears(handler.body, horse.vertices, options.min_clearance)
                           : std::all_of(sequence.begin(), sequence.end(), [&](const model::TriangleMesh& frame) {
                               return clears(handler.body, frame.vertices, options.min_clearance);
                             });
    if (clear) {
      handler.feet = feet;
      break;
    }
    handler.body.clear();
  }
  if (handler.body.empty()) {
    throw Error("handler: no place within 2 m of the horse's " + handler.stands_at +
                " clears the horse in every frame by " + std::to_string(options.min_clearance) + " m");
  }
  double nearest = std::numeric_limits<double>::infinity();
  for (int v : anchors.head) {
    const double d = (horse.vertices.row(v).transpose() - handler.hand).squaredNorm();
    if (d < nearest) {
      nearest = d;
      handler.rope_vertex = v;
    }
  }
  handler.rope_radius = 0.5 * options.rope_diameter;
  handler.rope_sag_fraction = options.rope_sag_fraction;
  return handler;
}

model::TriangleMesh handler_mesh(const Handler& handler) {
  std::vector<model::TriangleMesh> parts;
  for (const Capsule& capsule : handler.body) parts.push_back(capsule_mesh(capsule));
  return concatenate_meshes(parts);
}

std::vector<Eigen::Vector3d> rope_polyline(const Handler& handler, const model::TriangleMesh& horse,
                                           const Eigen::MatrixX3d& horse_normals, const Eigen::Vector3d& up,
                                           int samples) {
  if (handler.rope_vertex < 0 || handler.rope_vertex >= horse.vertices.rows()) {
    throw Error("handler: rope vertex " + std::to_string(handler.rope_vertex) + " is not a vertex of the horse mesh");
  }
  const Eigen::Vector3d end = horse.vertices.row(handler.rope_vertex).transpose() +
                              handler.rope_radius * horse_normals.row(handler.rope_vertex).transpose();
  const double sag = handler.rope_sag_fraction * (end - handler.hand).norm();
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i <= samples; ++i) {
    const double s = static_cast<double>(i) / samples;
    points.push_back(handler.hand + s * (end - handler.hand) - 4.0 * sag * s * (1.0 - s) * up);
  }
  return points;
}

}  // namespace varen::tools
