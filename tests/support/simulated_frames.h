#pragma once
// Simulated raw frames with per-point ground truth for the cleaning's accuracy tests, benchmarks
// and measurements: a body model posed by the motion library, scanned by the capture simulator
// (tools/scan_capture.h) with floor, handler and lead rope, kept in memory.

#include <cstdint>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"
#include "varen/tools/simulator/motions.h"
#include "varen/tools/simulator/scan_capture.h"

namespace varen::testing {

struct SimulatedFrame {
  std::string name;            // "<motion>/<frame>".
  model::PointCloud raw;       // The scan, metres, no normals.
  tools::ScanCapture capture;  // Labels and horse faces of every raw point.
  model::TriangleMesh horse;   // The ground-truth horse of this frame (model vertex order).
};

struct SimulatedFrameSpec {
  // Sequence k plays motions[k % size]; each has its own heading, floor tilt and handler.
  std::vector<std::string> motions = {"walk-in-place", "lift-front", "neck-side", "lift-hind", "neck-forward", "stand"};
  int sequences = 6;
  // Frame f of a sequence is at motion phase phase_offset + f / frames_per_sequence (cycles wrap).
  int frames_per_sequence = 4;
  double phase_offset = 0.0;
  // Approximate raw points per frame (the rig's ray grid is scaled to it).
  long long points_per_frame = 200000;
  std::uint64_t seed = 1;
  int threads = 2;
};

// Frames in sequence order. Throws varen::Error when a motion is unknown or a capture cannot be planned.
std::vector<SimulatedFrame> simulate_frames(const model::BodyModel& model, const tools::MotionLibrary& motions,
                                            const SimulatedFrameSpec& spec);

// The part (BodyModel::parts name) of every raw horse point, "" for points that are not horse:
// the part of the first vertex of the horse face the point came from.
std::vector<std::string> horse_point_parts(const SimulatedFrame& frame, const model::BodyModel& model);

}  // namespace varen::testing
