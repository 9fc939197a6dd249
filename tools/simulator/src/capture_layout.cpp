#include "varen/tools/simulator/capture_layout.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/math_constants.h"
#include "varen/tools/simulator/synth_random.h"

namespace varen::tools {
namespace {

using model::kPi;

// Random stream ids of the planning steps, fixed so adding a step does not shift the others.
enum Stream : std::uint64_t { kTiltStream = 1, kHandlerStream = 2, kHoleStream = 3, kFrameStream = 4 };

nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A horizontal unit vector orthogonal to `up`, along the world x axis as far as possible.
Eigen::Vector3d floor_u_axis(const Eigen::Vector3d& up) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX() - up.x() * up;
  return x.normalized();
}

}  // namespace

Eigen::Matrix3d random_floor_tilt(double max_degrees, std::uint64_t seed) {
  SynthRandom random(seed, {kTiltStream});
  const double tilt = random.uniform(0.0, max_degrees) * kPi / 180.0;
  const double azimuth = random.uniform(0.0, 2.0 * kPi);
  return Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), 0.0, std::sin(azimuth))).toRotationMatrix();
}

void rotate_mesh(model::TriangleMesh& mesh, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& pivot) {
  mesh.vertices = ((mesh.vertices.rowwise() - pivot.transpose()) * rotation.transpose()).rowwise() + pivot.transpose();
  if (mesh.normals.rows() > 0) mesh.normals = mesh.normals * rotation.transpose();
}

std::vector<int> faces_touching(const Eigen::MatrixX3i& faces, const std::vector<int>& vertices) {
  std::vector<char> selected;
  for (int v : vertices) {
    if (v < 0) continue;
    if (static_cast<std::size_t>(v) >= selected.size()) selected.resize(static_cast<std::size_t>(v) + 1, 0);
    selected[static_cast<std::size_t>(v)] = 1;
  }
  std::vector<int> result;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(faces(f, k));
      if (v < selected.size() && selected[v]) {
        result.push_back(static_cast<int>(f));
        break;
      }
    }
  }
  return result;
}

CaptureLayout plan_capture(const model::TriangleMesh& first_frame, const HorseAnchors& anchors,
                           const CaptureOptions& options, const std::vector<model::TriangleMesh>& sequence) {
  const Eigen::MatrixX3d& v = first_frame.vertices;
  if (v.rows() == 0 || first_frame.faces.rows() == 0) throw Error("capture: the horse mesh has no faces");
  CaptureLayout layout;
  layout.seed = options.seed;
  layout.threads = options.threads;
  layout.noise = options.noise;

  // Floor: the support plane with the given normal, touching the horse's lowest point.
  const Eigen::Vector3d floor_normal = options.floor.normal.normalized();
  if (!(floor_normal.y() > 0.5)) throw Error("capture: the floor normal must point up (its y above 0.5)");
  const double floor_offset = (v * floor_normal).minCoeff();
  const Eigen::Vector3d footprint_center(0.5 * (v.col(0).maxCoeff() + v.col(0).minCoeff()), 0.0,
                                         0.5 * (v.col(2).maxCoeff() + v.col(2).minCoeff()));
  // The point of the plane straight below the footprint centre.
  const Eigen::Vector3d floor_point = footprint_center + (floor_offset - footprint_center.dot(floor_normal)) /
                                                             floor_normal.y() * Eigen::Vector3d::UnitY();
  layout.up = options.floor.enabled ? floor_normal : Eigen::Vector3d::UnitY();

  if (options.handler_enabled) {
    SynthRandom handler_random(options.seed, {kHandlerStream});
    layout.handler =
        place_handler(first_frame, anchors, layout.up, floor_point, options.handler, handler_random, sequence);
  }

  if (options.floor.enabled) {
    FloorPatch floor;
    floor.normal = floor_normal;
    floor.u_axis = floor_u_axis(floor_normal);
    Eigen::MatrixX3d occupied = v;
    if (layout.handler) {
      const Eigen::MatrixX3d body = handler_mesh(*layout.handler).vertices;
      occupied.conservativeResize(v.rows() + body.rows(), 3);
      occupied.bottomRows(body.rows()) = body;
    }
    const Eigen::VectorXd u = (occupied.rowwise() - floor_point.transpose()) * floor.u_axis;
    const Eigen::VectorXd w = (occupied.rowwise() - floor_point.transpose()) * floor.v_axis();
    const double half_length = 0.5 * options.rig.volume_length, half_width = 0.5 * options.rig.volume_width;
    const double u_low = std::max(-half_length, u.minCoeff() - options.floor.margin);
    const double u_high = std::min(half_length, u.maxCoeff() + options.floor.margin);
    const double w_low = std::max(-half_width, w.minCoeff() - options.floor.margin);
    const double w_high = std::min(half_width, w.maxCoeff() + options.floor.margin);
    floor.center = floor_point + 0.5 * (u_low + u_high) * floor.u_axis + 0.5 * (w_low + w_high) * floor.v_axis();
    floor.half_u = 0.5 * std::max(0.0, u_high - u_low);
    floor.half_v = 0.5 * std::max(0.0, w_high - w_low);
    layout.floor = floor;
  }

  SynthRandom hole_random(options.seed, {kHoleStream});
  for (int h = 0; h < options.holes.count; ++h) {
    const int vertex = static_cast<int>(hole_random.below(static_cast<std::uint64_t>(v.rows())));
    layout.holes.emplace_back(vertex, hole_random.uniform(options.holes.min_radius, options.holes.max_radius));
  }
  layout.removed_faces = faces_touching(first_frame.faces, options.removed_vertices);

  const Eigen::Vector3d target = 0.5 * (v.colwise().maxCoeff() + v.colwise().minCoeff()).transpose();
  layout.pods = make_scanner_rig(options.rig, floor_point, target);
  if (options.points_per_frame > 0) {
    // A pilot scan on a grid 4 times coarser each way predicts the count at full density.
    constexpr double kPilotScale = 0.25;
    CaptureLayout pilot = layout;
    pilot.pods = scale_ray_grid(layout.pods, kPilotScale);
    const ScanCapture pilot_scan = capture_frame(first_frame, pilot, 0);
    const double full_count =
        std::max<double>(1.0, static_cast<double>(pilot_scan.size())) / (kPilotScale * kPilotScale);
    layout.grid_scale = std::sqrt(static_cast<double>(options.points_per_frame) / full_count);
    layout.pods = scale_ray_grid(layout.pods, layout.grid_scale);
  }
  return layout;
}

SceneMesh build_capture_scene(const model::TriangleMesh& horse, const CaptureLayout& layout) {
  SceneMesh scene;
  append_to_scene(scene, horse.vertices, horse.faces, PointLabel::Horse);
  scene.floor = layout.floor;
  if (layout.handler) {
    const model::TriangleMesh body = handler_mesh(*layout.handler);
    append_to_scene(scene, body.vertices, body.faces, PointLabel::Handler);
    const model::TriangleMesh rope =
        tube_mesh(rope_polyline(*layout.handler, horse, vertex_normals(horse), layout.up), layout.handler->rope_radius);
    append_to_scene(scene, rope.vertices, rope.faces, PointLabel::Rope);
  }
  return scene;
}

ScanCapture capture_frame(const model::TriangleMesh& horse, const CaptureLayout& layout, int frame_index) {
  ScanCaptureOptions options;
  options.noise = layout.noise;
  options.threads = layout.threads;
  options.seed = SynthRandom(layout.seed, {kFrameStream, static_cast<std::uint64_t>(frame_index)}).next_u64();
  options.removed_horse_faces = layout.removed_faces;
  for (const auto& [vertex, radius] : layout.holes) {
    if (vertex >= horse.vertices.rows()) throw Error("capture: a hole's vertex is outside the frame's mesh");
    options.holes.push_back({horse.vertices.row(vertex).transpose(), radius});
  }
  return capture_scan(build_capture_scene(horse, layout), layout.pods, options);
}

nlohmann::json layout_to_json(const CaptureLayout& layout) {
  nlohmann::json json;
  json["units"] = "m";
  json["frame"] = "world = the input mesh's frame (y up)";
  json["seed"] = layout.seed;
  json["grid_scale"] = layout.grid_scale;
  json["pods"] = rig_to_json(layout.pods);
  json["noise"] = {{"range_sigma", layout.noise.range_sigma},
                   {"floor_range_sigma", layout.noise.floor_range_sigma},
                   {"outlier_fraction", layout.noise.outlier_fraction},
                   {"max_incidence_degrees", layout.noise.max_incidence_degrees}};
  if (layout.floor) {
    json["floor"] = {{"center", vector_json(layout.floor->center)},
                     {"normal", vector_json(layout.floor->normal)},
                     {"u_axis", vector_json(layout.floor->u_axis)},
                     {"half_extents", {layout.floor->half_u, layout.floor->half_v}}};
  } else {
    json["floor"] = nullptr;
  }
  if (layout.handler) {
    const Handler& handler = *layout.handler;
    nlohmann::json capsules = nlohmann::json::array();
    for (const Capsule& c : handler.body) {
      capsules.push_back({{"a", vector_json(c.a)}, {"b", vector_json(c.b)}, {"radius", c.radius}});
    }
    json["handler"] = {{"height", handler.height},
                       {"stands_at", handler.stands_at},
                       {"side", handler.side},
                       {"feet", vector_json(handler.feet)},
                       {"hand", vector_json(handler.hand)},
                       {"rope_vertex", handler.rope_vertex},
                       {"rope_diameter", 2 * handler.rope_radius},
                       {"capsules", capsules}};
  } else {
    json["handler"] = nullptr;
  }
  nlohmann::json holes = nlohmann::json::array();
  for (const auto& [vertex, radius] : layout.holes) holes.push_back({{"vertex", vertex}, {"radius", radius}});
  json["holes"] = holes;
  json["removed_face_count"] = layout.removed_faces.size();
  return json;
}

}  // namespace varen::tools
