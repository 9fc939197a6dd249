#include "varen/tools/simulator/synth_dataset.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/npy.h"
#include "varen/model/io/params_io.h"
#include "varen/model/math_constants.h"
#include "varen/model/rotation.h"
#include "varen/registration/landmarks.h"
#include "varen/tools/simulator/capture_placement.h"
#include "varen/tools/simulator/capture_writer.h"
#include "varen/tools/simulator/horse_anchors.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;
using model::kPi;
constexpr double kDegree = kPi / 180.0;

// Random stream ids, fixed so that adding a stream does not shift the others.
enum Stream : std::uint64_t { kHorseStream = 100, kSequenceStream = 101, kLandmarkStream = 102 };

// The scanned surface: the model instance plus the horse's offset field along the vertex normals.
model::TriangleMesh ground_truth_mesh(const model::BodyModel& model, const model::Params& params,
                                      const Eigen::VectorXd& offsets) {
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, params).vertices;
  mesh.faces = model.faces;
  const Eigen::MatrixX3d normals = vertex_normals(mesh);
  mesh.vertices += (normals.array().colwise() * offsets.array()).matrix();
  return mesh;
}

// Sets global_orient and transl so that the frame posed by `params` (shape and body_pose set)
// sits at `placement`: heading, then tilt, lowest point at y = 0 before the tilt's lift.
void place(model::Params& params, const model::BodyModel& model, const CapturePlacement& placement) {
  params.global_orient = model::axis_angle(placement.tilt * placement.heading);
  params.transl.setZero();
  const Eigen::MatrixX3d v = model::evaluate(model, params).vertices;
  const double cx = 0.5 * (v.col(0).maxCoeff() + v.col(0).minCoeff());
  const double cz = 0.5 * (v.col(2).maxCoeff() + v.col(2).minCoeff());
  params.transl = Eigen::Vector3d(placement.position.x() - cx, -v.col(1).minCoeff(), placement.position.y() - cz);
}

registration::Landmarks landmarks_of(const model::BodyModel& model, const model::TriangleMesh& mesh) {
  registration::Landmarks landmarks;
  for (const auto& [name, vertex] : model.landmarks) landmarks[name] = mesh.vertices.row(vertex).transpose();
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

struct FrameTarget {
  std::string scan_dir;
  std::string truth_dir;
  std::string stem;
};

// Ground truth first, the scan last: a scan never exists without its truth.
long long write_frame(const FrameTarget& target, const model::BodyModel& model, const model::Params& params,
                      const model::TriangleMesh& mesh, const CaptureLayout& layout, int frame_index, model::Units units,
                      const nlohmann::json& extra) {
  fs::create_directories(target.truth_dir);
  model::write_params((fs::path(target.truth_dir) / (target.stem + ".params.json")).string(), params, model);
  registration::write_landmarks((fs::path(target.truth_dir) / (target.stem + ".landmarks.json")).string(),
                                landmarks_of(model, mesh));
  const ScanCapture scan = capture_frame(mesh, layout, frame_index);
  write_capture_frame(capture_frame_paths(target.scan_dir, target.truth_dir, target.stem), scan, mesh, layout, units,
                      extra);
  return scan.size();
}

}  // namespace

SynthDatasetSummary generate_synth_dataset(const model::BodyModel& model, const MotionLibrary& motions,
                                           const std::string& out_dir, const SynthDatasetOptions& options) {
  if (options.horses < 1 || options.frames < 1 || options.sequences_per_horse < 0) {
    throw Error("synth dataset: need at least one horse and one frame per sequence");
  }
  if (model.landmarks.empty()) throw Error("model '" + model.name + "': has no landmarks to annotate");
  std::vector<std::string> motion_names = options.motions;
  if (motion_names.empty()) {
    for (const auto& [name, motion] : motions) motion_names.push_back(name);
  }
  for (const std::string& name : motion_names) {
    if (motions.count(name) == 0) {
      std::string known;
      for (const auto& [motion, unused] : motions) known += (known.empty() ? "" : ", ") + motion;
      throw Error("synth dataset: unknown motion '" + name + "' (known: " + known + ")");
    }
    motion_body_pose_at(motions.at(name), model, 0.5);  // Checks the joint names up front.
  }
  if (options.sequences_per_horse > 0 && motion_names.empty())
    throw Error("synth dataset: the motion library is empty");

  const fs::path out(out_dir);
  const fs::path truth_root = out / "ground-truth";
  const HorseAnchorParts anchor_parts;
  SynthDatasetSummary summary;
  nlohmann::json horses_json = nlohmann::json::object();

  for (int h = 0; h < options.horses; ++h) {
    const std::string horse = numbered_name("horse_", h, 3);
    SynthRandom horse_random(options.seed, {kHorseStream, static_cast<std::uint64_t>(h)});
    model::Params shape = model::Params::zero(model);
    for (Eigen::Index b = 0; b < shape.betas.size(); ++b) shape.betas[b] = horse_random.normal();
    const Eigen::VectorXd offsets = smooth_offset_field(model.v_template, options.offsets, horse_random);
    fs::create_directories(truth_root / horse);
    write_file_atomically((truth_root / horse / "offsets.npy").string(), serialize_npy(NdArray::from_matrix(offsets)));
    horses_json[horse] = {{"betas", std::vector<double>(shape.betas.data(), shape.betas.data() + shape.betas.size())},
                          {"offset_amplitude", options.offsets.amplitude}};

    // Capture k of horse h: k = 0 is the prototype, k = 1.. the sequences.
    for (int k = 0; k <= options.sequences_per_horse; ++k) {
      SynthRandom sequence_random(options.seed,
                                  {kSequenceStream, static_cast<std::uint64_t>(h), static_cast<std::uint64_t>(k)});
      CaptureOptions capture = options.capture;
      capture.seed = sequence_random.next_u64();
      const CapturePlacement placement =
          random_capture_placement(options.capture.floor.max_tilt_degrees, options.max_heading_degrees,
                                   options.max_placement, capture.seed, sequence_random);
      capture.floor.normal = placement.tilt * Eigen::Vector3d::UnitY();
      const bool prototype = k == 0;
      const Motion* motion = prototype ? nullptr
                                       : &motions.at(motion_names[static_cast<std::size_t>(
                                             (h * options.sequences_per_horse + k - 1) % motion_names.size())]);
      const double jitter =
          (prototype ? options.prototype_pose_degrees : options.sequence_pose_jitter_degrees) * kDegree;
      Eigen::MatrixX3d pose_offset(model.num_joints() - 1, 3);
      for (Eigen::Index i = 0; i < pose_offset.size(); ++i)
        pose_offset.data()[i] = sequence_random.uniform(-jitter, jitter);

      const std::string sequence = prototype ? "prototype" : motion->name;
      const fs::path scan_dir = prototype ? out / horse / "prototype" : out / horse / "sequences" / sequence;
      const fs::path truth_dir =
          prototype ? truth_root / horse / "prototype" : truth_root / horse / "sequences" / sequence;
      const int frames = prototype ? 1 : options.frames;

      auto frame_params = [&](int frame) {
        model::Params params = shape;
        params.body_pose = pose_offset;
        if (motion != nullptr) params.body_pose += motion_body_pose(*motion, model, frame, frames);
        return params;
      };
      model::Params first = frame_params(0);
      place(first, model, placement);
      std::vector<model::Params> frame_parameters;
      std::vector<model::TriangleMesh> meshes;
      for (int f = 0; f < frames; ++f) {
        model::Params params = frame_params(f);
        params.global_orient = first.global_orient;
        params.transl = first.transl;
        meshes.push_back(ground_truth_mesh(model, params, offsets));
        frame_parameters.push_back(std::move(params));
      }
      const model::TriangleMesh& first_mesh = meshes.front();
      const CaptureLayout layout =
          plan_capture(first_mesh, find_horse_anchors(first_mesh, Eigen::Vector3d::UnitY(), &model.parts, anchor_parts),
                       capture, meshes);

      SynthRandom landmark_random(options.seed,
                                  {kLandmarkStream, static_cast<std::uint64_t>(h), static_cast<std::uint64_t>(k)});
      std::vector<bool> annotated(static_cast<std::size_t>(frames), false);
      bool any = false;
      for (int f = 0; f < frames; ++f)
        any |= (annotated[f] = landmark_random.uniform() < options.landmark_frame_fraction);
      if (!any) annotated[landmark_random.below(static_cast<std::uint64_t>(frames))] = true;

      std::map<std::string, registration::Landmarks> sequence_landmarks;
      for (int f = 0; f < frames; ++f) {
        const model::Params& params = frame_parameters[static_cast<std::size_t>(f)];
        const model::TriangleMesh& mesh = meshes[static_cast<std::size_t>(f)];
        const std::string stem = prototype ? "scan" : numbered_name("frame_", f, 6);
        nlohmann::json extra = {{"horse", horse},
                                {"sequence", sequence},
                                {"frame_index", f},
                                {"motion", motion ? motion->name : "prototype"}};
        summary.points += write_frame({scan_dir.string(), truth_dir.string(), stem}, model, params, mesh, layout, f,
                                      options.units, extra);
        if (annotated[f]) {
          const registration::Landmarks noisy =
              annotate(landmarks_of(model, mesh), options.landmark_noise, landmark_random);
          if (prototype) {
            registration::write_landmarks((scan_dir / (stem + ".landmarks.json")).string(), noisy);
          } else {
            sequence_landmarks[stem] = noisy;
          }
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

  nlohmann::json dataset = {{"model", model.name},
                            {"seed", options.seed},
                            {"horses", horses_json},
                            {"frames_per_sequence", options.frames},
                            {"sequences_per_horse", options.sequences_per_horse},
                            {"motions", motion_names},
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
