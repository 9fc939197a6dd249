#pragma once
// Everything about a capture that stays fixed over a sequence (the pods, the floor, the handler,
// the holes, the parts left out) and the per-frame scan built from it.
//
//   CaptureLayout layout = plan_capture(first_frame, anchors, options, frames);
//   for each frame:  ScanCapture scan = capture_frame(frame_mesh, layout, noise, frame_index);
//
// World frame: the mesh's (metres, y up). The floor is the horse's support plane with the given
// normal. A tilted floor the horse stands on is made by tilting the horse: draw a rotation with
// random_floor_tilt, apply it to the meshes (and so to the ground truth) and pass rotation * +y
// as the floor normal. The rig stays level.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <vector>

#include "varen/model/mesh.h"
#include "varen/tools/geometry/scene_mesh.h"
#include "varen/tools/simulator/handler_figure.h"
#include "varen/tools/simulator/horse_anchors.h"
#include "varen/tools/simulator/scan_capture.h"
#include "varen/tools/simulator/scanner_rig.h"

namespace varen::tools {

struct FloorOptions {
  bool enabled = true;
  // Unit normal of the floor; the plane touches the horse's lowest point along it.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  // Largest tilt of the floor against the rig (degrees), for callers that draw the tilt with
  // random_floor_tilt: real capture floors are rarely level with the rig's axes.
  double max_tilt_degrees = 2.0;
  // The visible floor: the horizontal bounding box of the horse and the handler grown by this
  // margin (metres), clipped to the capture volume.
  double margin = 0.8;
};

struct HoleOptions {
  // Holes on the horse surface (centred on random vertices, so they move with the horse).
  int count = 0;
  // Radius range (metres).
  double min_radius = 0.03;
  double max_radius = 0.12;
};

struct CaptureOptions {
  ScannerRigOptions rig;
  FloorOptions floor;
  // No handler (and no rope) when false.
  bool handler_enabled = true;
  HandlerOptions handler;
  HoleOptions holes;
  ScanNoiseOptions noise;
  // Horse vertices whose faces return no points (see part_vertices for parts by name).
  std::vector<int> removed_vertices;
  // Approximate number of points per frame: the ray grid of every pod is scaled (same field of
  // view) so that the first frame gives about this many. 0 keeps the rig's grid as it is.
  long long points_per_frame = 0;
  // Keys every random choice; the same seed gives the same bytes.
  std::uint64_t seed = 0;
  // Worker threads for ray casting; 0 means all cores.
  int threads = 0;
};

struct CaptureLayout {
  std::vector<CameraPod> pods;
  std::optional<FloorPatch> floor;
  std::optional<Handler> handler;
  std::vector<std::pair<int, double>> holes;  // (horse vertex at the centre, radius in metres).
  std::vector<int> removed_faces;             // Horse faces that return nothing.
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  double grid_scale = 1.0;  // Ray grid scale applied to the rig's pods.
  std::uint64_t seed = 0;
  int threads = 0;
  ScanNoiseOptions noise;
};

// Plans the capture of a sequence on its frame `first_frame`: the floor touches that frame's
// lowest point and the handler stands beside it. `sequence` holds every frame of the sequence,
// `first_frame` among them (its topology), so that the handler clears the horse in all of them; empty
// means `first_frame` alone. Throws varen::Error on an empty mesh, invalid rig options, or a
// handler that cannot be placed.
CaptureLayout plan_capture(const model::TriangleMesh& first_frame, const HorseAnchors& anchors,
                           const CaptureOptions& options, const std::vector<model::TriangleMesh>& sequence = {});

// The scene of one frame: the horse as given, the floor, the handler and the rope tied to the
// horse's head in this frame.
SceneMesh build_capture_scene(const model::TriangleMesh& horse, const CaptureLayout& layout);

// Scans frame `frame_index` of the sequence (its random draws differ from every other frame's).
ScanCapture capture_frame(const model::TriangleMesh& horse, const CaptureLayout& layout, int frame_index);

// A rotation by an angle uniform in [0, max_degrees] about a random horizontal axis.
Eigen::Matrix3d random_floor_tilt(double max_degrees, std::uint64_t seed);

// Rotates `mesh` by `rotation` about `pivot` (world frame).
void rotate_mesh(model::TriangleMesh& mesh, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& pivot);

// Faces with at least one vertex in `vertices`.
std::vector<int> faces_touching(const Eigen::MatrixX3i& faces, const std::vector<int>& vertices);

// The layout as JSON (pods, floor, handler, holes, removed face count, seed, grid scale), metres.
nlohmann::json layout_to_json(const CaptureLayout& layout);

}  // namespace varen::tools
