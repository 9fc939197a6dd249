#pragma once
// Post-alignment cleaning (paper section 3.2, Figure 8): once a frame is registered, the scan
// points that belong to the horse lie near its registered body parts. One box around the whole
// horse still holds pieces of the handler standing by the head or the shoulder; a set of boxes,
// one around each group of parts (legs, body, neck, head, tail), does not. Each box is oriented
// along its group's principal axes, inflated by a margin, and every scan point outside all
// boxes is dropped. What remains is then measured against the registered mesh: a large maximum
// scan-to-mesh distance means the registration (or the cleaning) went wrong, and the frame is
// flagged.
//
// Frames: the scan and the registration mesh share one frame (the scan's, metres). The mesh is
// in the model's vertex order, at full resolution (V vertices) or low resolution (the model's
// low_res_vertex_count prefix); parts are BodyModel::parts, the model's dominant-joint parts
// keyed by joint name.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"

namespace varen::cleaning {

// Parts that share one box. A limb bends at its joints, so a limb gets one box per stiff
// segment rather than one around all of it.
struct BoxGroup {
  std::string name;                // e.g. "head", "left_front_lower_leg".
  std::vector<std::string> parts;  // Names of BodyModel::parts (joint names).
};

struct PostcleanOptions {
  // The boxes. The shipped set (share/configs/postclean.json, read_postclean_config) covers
  // every part of the VAREN joint tree in 13 groups. A VAREN part the model lacks is left out of
  // its group (model/io/config_names.h), a group left with no part is dropped, and a non-empty
  // part of the model in no group gets a box of its own, so no part loses its points; a model
  // with no part at all gets one box around the whole mesh.
  std::vector<BoxGroup> groups;
  // The config file the groups came from, named when one of their parts is skipped or unknown.
  std::string groups_source;
  // Distance (metres) each box grows by on every side. Covers the scan noise, the registration
  // error and the surface between neighbouring groups; larger keeps more of what stands close to
  // the horse (a rope by the head).
  double margin = 0.03;
  // A frame whose maximum scan-to-mesh distance (metres, over the points kept) exceeds this is
  // flagged. Default: above the largest maximum (0.051 m, scanner outliers that survive the
  // cleaning inside the boxes) measured on 24 simulated frames with the ground-truth mesh as the
  // registration (docs/BENCHMARKS.md, "Cleaning"); lower it to catch smaller registration
  // failures at the price of flagging frames for their residual outliers.
  double max_distance_threshold = 0.06;
  // Points inside a box but farther than this (metres) from the registered surface are dropped
  // too (paper 3.2). Off by default (infinity): a registration that missed part of the horse (a
  // head turned the other way, a horse the model cannot shape) leaves that part's points centimetres
  // away, and a cut would take them out of the scan that judges the fit and trains on it. What the
  // cut would take on a good fit, the last centimetres of a lead rope where it touches the head
  // and scanner outliers inside a box, is a few points in ten thousand after the cleaning
  // (docs/BENCHMARKS.md, "Postclean distance cut"). Set it (e.g. 0.01, above the scan noise and
  // a refined registration's error) only when the registrations are known to be good.
  // The flag above is judged before this cut.
  double max_point_distance = std::numeric_limits<double>::infinity();
  // Threads for the box test and the distances; <= 0: all cores.
  int threads = 0;
  // Names used in error messages (the scan and the registration files).
  std::string source;
  std::string registration_source;
};

// A box around part of the registered mesh: the points x with |axes^T (x - center)| <= half_extents.
struct OrientedBox {
  std::string name;                                        // The group's name.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();        // Scan frame, metres.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();      // Columns: unit axes, longest extent first.
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // Metres along each axis, margin included.

  bool contains(const Eigen::Vector3d& point) const;
};

struct PostcleanResult {
  std::vector<OrientedBox> boxes;  // One per group, in options.groups order.
  std::vector<int> box_points;     // Scan points inside each box (a point may be in several).
  // Per scan point: 1 inside at least one box and within max_point_distance of the surface.
  std::vector<unsigned char> kept_mask;
  std::vector<int> kept;  // Ascending indices of the points kept.
  // Distance (metres) from each kept point to the registered surface, in `kept` order.
  std::vector<double> distances;
  int inside_boxes = 0;         // Points inside at least one box.
  int removed_by_distance = 0;  // Of those, the points farther than max_point_distance.
  // Largest distance to the surface over the points inside the boxes, before the distance cut
  // (0 when no point is inside), and the scan index of that point (-1: none).
  double max_distance = 0.0;
  int farthest_point = -1;
  bool flagged = false;     // max_distance > options.max_distance_threshold, or nothing kept.
  std::string flag_reason;  // A sentence when flagged, else empty.
  double seconds = 0.0;
};

// The boxes of `registration` for `groups` (and one per ungrouped part, see PostcleanOptions),
// inflated by `margin`. Throws varen::Error naming options.registration_source when the mesh has
// neither the model's V nor its low-resolution vertex count, and naming options.groups_source
// when a group names a part that is neither the model's nor VAREN's, or has no vertex at the
// mesh's resolution.
std::vector<OrientedBox> part_boxes(const model::TriangleMesh& registration, const model::BodyModel& model,
                                    const PostcleanOptions& options);

// Drops the points of `scan` outside every box and measures what remains against
// `registration`. Throws varen::Error as part_boxes does, when the scan is empty or holds a NaN
// or infinite coordinate (naming options.source), or when the registration has no faces.
PostcleanResult postclean_scan(const model::PointCloud& scan, const model::TriangleMesh& registration,
                               const model::BodyModel& model, const PostcleanOptions& options);

// Options from a JSON file: {"margin": m, "max_distance_threshold": m, "max_point_distance": m or
// null (no cut), "groups": [{"name": ..., "parts": [...]}, ...]} (docs/FORMATS.md, "Post-cleaning");
// absent keys keep the defaults of PostcleanOptions. Throws varen::Error naming the file and the key.
PostcleanOptions read_postclean_config(const std::string& path);

// share/configs/postclean.json of the source tree ($VAREN_POSTCLEAN_CONFIG when set).
std::string default_postclean_config_path();

}  // namespace varen::cleaning
