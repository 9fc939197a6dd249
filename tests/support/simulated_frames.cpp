#include "support/simulated_frames.h"

#include <Eigen/Geometry>
#include <cmath>

#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/math_constants.h"
#include "varen/tools/simulator/capture_layout.h"
#include "varen/tools/simulator/horse_anchors.h"
#include "varen/tools/simulator/synth_random.h"

namespace varen::testing {

namespace {

using model::kPi;

model::TriangleMesh posed_horse(const model::BodyModel& model, const model::Params& params) {
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, params).vertices;
  mesh.faces = model.faces;
  return mesh;
}

}  // namespace

std::vector<SimulatedFrame> simulate_frames(const model::BodyModel& model, const tools::MotionLibrary& motions,
                                            const SimulatedFrameSpec& spec) {
  std::vector<SimulatedFrame> frames;
  for (int k = 0; k < spec.sequences; ++k) {
    const std::string& motion_name = spec.motions[static_cast<std::size_t>(k) % spec.motions.size()];
    const auto motion = motions.find(motion_name);
    if (motion == motions.end()) throw Error("simulate_frames: unknown motion '" + motion_name + "'");
    tools::SynthRandom random(spec.seed, {static_cast<std::uint64_t>(k)});
    tools::CaptureOptions capture;
    capture.seed = random.next_u64();
    capture.points_per_frame = spec.points_per_frame;
    capture.threads = spec.threads;
    const Eigen::Matrix3d tilt = tools::random_floor_tilt(capture.floor.max_tilt_degrees, capture.seed);
    capture.floor.normal = tilt * Eigen::Vector3d::UnitY();
    model::Params params = model::Params::zero(model);
    const double heading = random.uniform(0.0, 2.0 * kPi);
    params.global_orient = heading * Eigen::Vector3d::UnitY();

    tools::CaptureLayout layout;
    for (int f = 0; f < spec.frames_per_sequence; ++f) {
      double phase = (spec.phase_offset + static_cast<double>(f) / spec.frames_per_sequence) * motion->second.cycles;
      params.body_pose = tools::motion_body_pose_at(motion->second, model, phase - std::floor(phase));
      SimulatedFrame frame;
      frame.name = motion_name + "/" + std::to_string(f);
      frame.horse = posed_horse(model, params);
      tools::rotate_mesh(frame.horse, tilt, Eigen::Vector3d::Zero());
      if (f == 0)
        layout = tools::plan_capture(
            frame.horse, tools::find_horse_anchors(frame.horse, Eigen::Vector3d::UnitY(), &model.parts), capture);
      frame.capture = tools::capture_frame(frame.horse, layout, f);
      frame.raw.points = frame.capture.points;
      frames.push_back(std::move(frame));
    }
  }
  return frames;
}

std::vector<std::string> horse_point_parts(const SimulatedFrame& frame, const model::BodyModel& model) {
  std::vector<std::string> vertex_part(static_cast<std::size_t>(model.num_vertices()));
  for (const auto& [name, vertices] : model.parts)
    for (int v : vertices) vertex_part[static_cast<std::size_t>(v)] = name;
  std::vector<std::string> parts(static_cast<std::size_t>(frame.capture.size()));
  for (Eigen::Index i = 0; i < frame.capture.size(); ++i) {
    const int face = frame.capture.horse_faces[i];
    if (face >= 0)
      parts[static_cast<std::size_t>(i)] = vertex_part[static_cast<std::size_t>(frame.horse.faces(face, 0))];
  }
  return parts;
}

}  // namespace varen::testing
