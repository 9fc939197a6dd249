#include "varen/tools/foreign/dataset.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/math_constants.h"
#include "varen/registration/landmarks.h"
#include "varen/tools/foreign/landmarks.h"
#include "varen/tools/simulator/capture_placement.h"
#include "varen/tools/simulator/capture_writer.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;
constexpr double kDegree = model::kPi / 180.0;

// Random stream ids of their own, apart from the model dataset's.
enum Stream : std::uint64_t { kAnatomyStream = 200, kCaptureStream = 201, kLandmarkStream = 202 };

// A capture's placement as the posed skin uses it: heading then tilt as one rotation about the
// origin, and the floor's normal.
struct Placement {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d floor_normal = Eigen::Vector3d::UnitY();
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // x, z (metres).
};

Placement random_placement(const ForeignDatasetOptions& options, std::uint64_t capture_seed, SynthRandom& random) {
  const CapturePlacement drawn = random_capture_placement(
      options.capture.floor.max_tilt_degrees, options.max_heading_degrees, options.max_placement, capture_seed, random);
  Placement placement;
  placement.rotation = drawn.tilt * drawn.heading;
  placement.floor_normal = drawn.tilt * Eigen::Vector3d::UnitY();
  placement.position = drawn.position;
  return placement;
}

// The posed skin turned into the capture's world (without its footprint shift).
model::TriangleMesh turned(model::TriangleMesh mesh, const Placement& placement) {
  mesh.vertices = mesh.vertices * placement.rotation.transpose();
  return mesh;
}

// Each turned frame's lowest point along the floor normal. A capture lifts all its frames by one
// height, so that the lowest of these touches the floor: a horse's body carries on through a
// stride. Lifting each frame by its own lowest point would drop a galloping horse by up to 0.2 m
// between frames, whenever another hoof happens to be lowest, and no tracker should be judged on that.
std::vector<double> lowest_heights(const std::vector<model::TriangleMesh>& frames, const Placement& placement) {
  std::vector<double> lowest;
  for (const model::TriangleMesh& mesh : frames) lowest.push_back((mesh.vertices * placement.floor_normal).minCoeff());
  return lowest;
}

// A turned frame placed on the floor by `lift`; the footprint centre is the first frame's
// (`anchor`, set when empty), so the horse gallops on the spot the capture planned.
model::TriangleMesh placed(model::TriangleMesh mesh, double lift, const Placement& placement, Eigen::Vector3d* anchor) {
  if (anchor->hasNaN()) {
    const Eigen::MatrixX3d& v = mesh.vertices;
    *anchor = Eigen::Vector3d(placement.position.x() - 0.5 * (v.col(0).maxCoeff() + v.col(0).minCoeff()), 0.0,
                              placement.position.y() - 0.5 * (v.col(2).maxCoeff() + v.col(2).minCoeff()));
  }
  mesh.vertices.rowwise() += (*anchor + Eigen::Vector3d(0.0, lift, 0.0)).transpose();
  return mesh;
}

registration::Landmarks landmarks_of(const ForeignHorse& horse, const model::TriangleMesh& mesh,
                                     const std::vector<std::string>& names) {
  registration::Landmarks landmarks;
  for (const std::string& name : names) landmarks[name] = mesh.vertices.row(horse.landmarks.at(name)).transpose();
  return landmarks;
}

registration::Landmarks annotate(const registration::Landmarks& exact, double rms, SynthRandom& random) {
  registration::Landmarks noisy;
  const double sigma = rms / std::sqrt(3.0);
  for (const auto& [name, point] : exact) {
    noisy[name] = point + sigma * Eigen::Vector3d(random.normal(), random.normal(), random.normal());
  }
  return noisy;
}

nlohmann::json horse_json(const ForeignHorse& horse) {
  nlohmann::json bones = nlohmann::json::array();
  for (const ForeignBone& bone : horse.skeleton.bones) {
    bones.push_back(
        {{"name", bone.name},
         {"parent", bone.parent < 0 ? std::string() : horse.skeleton.bones[static_cast<size_t>(bone.parent)].name},
         {"head", {bone.head.x(), bone.head.y(), bone.head.z()}},
         {"tail", {bone.tail.x(), bone.tail.y(), bone.tail.z()}}});
  }
  return {{"generator", "foreign"},
          {"anatomy", anatomy_to_json(horse.anatomy)},
          {"vertices", horse.rest.vertices.rows()},
          {"faces", horse.rest.faces.rows()},
          {"bones", bones},
          {"landmark_vertices", horse.landmarks}};
}

nlohmann::json pose_json(const ForeignHorse& horse, const Eigen::MatrixX3d& rotations, const std::string& gait,
                         int frame) {
  nlohmann::json pose = nlohmann::json::object();
  for (int b = 0; b < horse.skeleton.size(); ++b) {
    pose[horse.skeleton.bones[static_cast<size_t>(b)].name] = {rotations(b, 0), rotations(b, 1), rotations(b, 2)};
  }
  return {{"gait", gait}, {"frame_index", frame}, {"units", "radians, axis-angle per bone"}, {"bone_rotations", pose}};
}

void check_options(const ForeignGaitLibrary& gaits, const ForeignDatasetOptions& options,
                   const std::vector<std::string>& gait_names) {
  if (options.horses < 1) throw Error("--horses: need at least one horse, got " + std::to_string(options.horses));
  if (options.frames < 1) throw Error("--frames: need at least one frame, got " + std::to_string(options.frames));
  if (options.sequences_per_horse < 0) throw Error("--sequences-per-horse: must not be negative");
  const ForeignSkeleton probe = build_foreign_skeleton(ForeignAnatomy{});
  for (const std::string& name : gait_names) {
    if (gaits.count(name) == 0) {
      std::string known;
      for (const auto& [gait, unused] : gaits) known += (known.empty() ? "" : ", ") + gait;
      throw Error("--gait: unknown gait '" + name + "' (known: " + known + ")");
    }
    foreign_gait_pose(gaits.at(name), probe, 0.0);  // Checks the bone names up front.
  }
  if (options.sequences_per_horse > 0 && gait_names.empty()) throw Error("--gait: the gait library is empty");
  const std::vector<std::string> known = foreign_landmark_names();
  for (const std::string& name : options.landmark_names) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Error("landmark '" + name + "' has no place on a foreign horse (known: " + list + ")");
    }
  }
}

}  // namespace

ForeignDatasetSummary generate_foreign_dataset(const ForeignGaitLibrary& gaits, const std::string& out_dir,
                                               const ForeignDatasetOptions& options) {
  std::vector<std::string> gait_names = options.gaits;
  if (gait_names.empty()) {
    for (const auto& [name, gait] : gaits) gait_names.push_back(name);
  }
  check_options(gaits, options, gait_names);
  const std::vector<std::string> landmark_names =
      options.landmark_names.empty() ? foreign_landmark_names() : options.landmark_names;

  const fs::path out(out_dir);
  const fs::path truth_root = out / "ground-truth";
  HorseAnchorParts anchor_parts;
  anchor_parts.head = {"poll"};
  anchor_parts.left_shoulder = {"fore_left_shoulder", "fore_left_arm"};
  anchor_parts.right_shoulder = {"fore_right_shoulder", "fore_right_arm"};
  ForeignDatasetSummary summary;
  nlohmann::json horses_json = nlohmann::json::object();

  for (int h = 0; h < options.horses; ++h) {
    const std::string horse_name = numbered_name("horse_", h, 3);
    SynthRandom anatomy_random(options.seed, {kAnatomyStream, static_cast<std::uint64_t>(h)});
    const ForeignHorse horse = build_foreign_horse(random_foreign_anatomy(anatomy_random), options.horse);
    const std::map<std::string, std::vector<int>> parts = foreign_bone_parts(horse);
    fs::create_directories(truth_root / horse_name);
    model::write_mesh_ply((truth_root / horse_name / "rest.mesh.ply").string(), horse.rest);
    const nlohmann::json description = horse_json(horse);
    write_file_atomically((truth_root / horse_name / "horse.json").string(), description.dump(2) + "\n");
    horses_json[horse_name] = {
        {"anatomy", description["anatomy"]}, {"vertices", description["vertices"]}, {"faces", description["faces"]}};

    // Capture k of the horse: k = 0 is the prototype, k = 1.. the sequences.
    for (int k = 0; k <= options.sequences_per_horse; ++k) {
      SynthRandom capture_random(options.seed,
                                 {kCaptureStream, static_cast<std::uint64_t>(h), static_cast<std::uint64_t>(k)});
      CaptureOptions capture = options.capture;
      capture.seed = capture_random.next_u64();
      const Placement placement = random_placement(options, capture.seed, capture_random);
      capture.floor.normal = placement.floor_normal;
      const bool prototype = k == 0;
      const ForeignGait* gait =
          prototype
              ? nullptr
              : &gaits.at(
                    gait_names[static_cast<size_t>((h * options.sequences_per_horse + k - 1) % gait_names.size())]);
      const double jitter =
          (prototype ? options.prototype_pose_degrees : options.sequence_pose_jitter_degrees) * kDegree;
      Eigen::MatrixX3d pose_offset(horse.skeleton.size(), 3);
      for (Eigen::Index i = 0; i < pose_offset.size(); ++i)
        pose_offset.data()[i] = capture_random.uniform(-jitter, jitter);

      const std::string sequence = prototype ? "prototype" : gait->name;
      const fs::path scan_dir = prototype ? out / horse_name / "prototype" : out / horse_name / "sequences" / sequence;
      const fs::path truth_dir =
          prototype ? truth_root / horse_name / "prototype" : truth_root / horse_name / "sequences" / sequence;
      const int frames = prototype ? 1 : options.frames;

      SynthRandom landmark_random(options.seed,
                                  {kLandmarkStream, static_cast<std::uint64_t>(h), static_cast<std::uint64_t>(k)});
      std::vector<bool> annotated(static_cast<size_t>(frames), false);
      bool any = false;
      for (int f = 0; f < frames; ++f)
        any |= (annotated[static_cast<size_t>(f)] = landmark_random.uniform() < options.landmark_frame_fraction);
      if (!any) annotated[static_cast<size_t>(landmark_random.below(static_cast<std::uint64_t>(frames)))] = true;

      std::vector<Eigen::MatrixX3d> frame_rotations;
      std::vector<model::TriangleMesh> turned_frames;
      for (int f = 0; f < frames; ++f) {
        frame_rotations.push_back(pose_offset);
        if (gait != nullptr) frame_rotations.back() += foreign_gait_frame(*gait, horse.skeleton, f, frames);
        turned_frames.push_back(turned(pose_foreign_horse(horse, frame_rotations.back()), placement));
      }
      const std::vector<double> lowest = lowest_heights(turned_frames, placement);
      const auto grounded = std::min_element(lowest.begin(), lowest.end()) - lowest.begin();
      const double lift = -lowest[static_cast<size_t>(grounded)] / placement.floor_normal.y();
      Eigen::Vector3d anchor = Eigen::Vector3d::Constant(std::nan(""));
      std::vector<model::TriangleMesh> meshes;
      for (model::TriangleMesh& frame : turned_frames)
        meshes.push_back(placed(std::move(frame), lift, placement, &anchor));
      // The capture plans its floor under the frame that stands on it.
      const model::TriangleMesh& standing = meshes[static_cast<size_t>(grounded)];
      const CaptureLayout layout = plan_capture(
          standing, find_horse_anchors(standing, Eigen::Vector3d::UnitY(), &parts, anchor_parts), capture, meshes);
      std::map<std::string, registration::Landmarks> sequence_landmarks;
      for (int f = 0; f < frames; ++f) {
        const Eigen::MatrixX3d& rotations = frame_rotations[static_cast<size_t>(f)];
        const model::TriangleMesh& mesh = meshes[static_cast<size_t>(f)];
        const std::string stem = prototype ? "scan" : numbered_name("frame_", f, 6);
        const registration::Landmarks exact = landmarks_of(horse, mesh, landmark_names);
        // Ground truth first, the scan last: a scan never exists without its truth.
        fs::create_directories(truth_dir);
        registration::write_landmarks((truth_dir / (stem + ".landmarks.json")).string(), exact);
        write_file_atomically((truth_dir / (stem + ".pose.json")).string(),
                              pose_json(horse, rotations, sequence, f).dump(2) + "\n");
        const ScanCapture scan = capture_frame(mesh, layout, f);
        const nlohmann::json extra = {{"horse", horse_name},
                                      {"sequence", sequence},
                                      {"frame_index", f},
                                      {"generator", "foreign"},
                                      {"gait", gait ? gait->name : "prototype"}};
        write_capture_frame(capture_frame_paths(scan_dir.string(), truth_dir.string(), stem), scan, mesh, layout,
                            options.units, extra);
        summary.points += scan.size();
        if (!annotated[static_cast<size_t>(f)]) continue;
        const registration::Landmarks noisy = annotate(exact, options.landmark_noise, landmark_random);
        if (prototype) {
          registration::write_landmarks((scan_dir / (stem + ".landmarks.json")).string(), noisy);
        } else {
          sequence_landmarks[stem] = noisy;
        }
      }
      if (!prototype) {
        registration::write_sequence_landmarks((scan_dir / "landmarks.json").string(), sequence_landmarks);
        summary.sequences += 1;
        summary.frames += frames;
        summary.landmark_frames += static_cast<int>(sequence_landmarks.size());
      }
    }
    summary.horses += 1;
  }

  const nlohmann::json dataset = {
      {"generator", "foreign"},
      {"foreign", true},
      {"description", "horses made by the foreign generator (own anatomy, skeleton and topology), not by the model"},
      {"seed", options.seed},
      {"horses", horses_json},
      {"frames_per_sequence", options.frames},
      {"sequences_per_horse", options.sequences_per_horse},
      {"gaits", gait_names},
      {"landmarks", landmark_names},
      {"target_vertices", options.horse.target_vertices},
      {"scan_units", model::units_name(options.units)},
      {"points_per_frame", options.capture.points_per_frame},
      {"landmark_noise_rms", options.landmark_noise},
      {"landmark_frame_fraction", options.landmark_frame_fraction},
      {"summary",
       {{"sequences", summary.sequences},
        {"frames", summary.frames},
        {"points", summary.points},
        {"landmark_frames", summary.landmark_frames}}}};
  write_file_atomically((truth_root / "dataset.json").string(), dataset.dump(2) + "\n");
  return summary;
}

}  // namespace varen::tools
