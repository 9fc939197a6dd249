#pragma once
// Handler and lead-rope removal: the rope joins the handler and the horse into one cluster;
// this step cuts it.
//
// The cluster is binned into voxels of `voxel_size`. Each voxel looks at the voxel centroids
// within `shape_radius`: where their spread is a line (second principal standard deviation
// below `thin_ratio` of the first and below `thin_width`) the voxel is THIN, else THICK. A rope
// is thin along its whole length; a sheet of surface is thick even at its borders (a half disc
// has a ratio of about 0.53). The horse's thin parts (ear tips, a thin tail, scan borders) are
// thin too: what tells them from a rope is where they lead.
//
//  - Thick voxels linked within `adjacency_radius` form components. The horse is the largest
//    (with a prior: every component that lies mostly within `prior_margin` of the prior
//    surface). Other components holding at least `min_body_fraction` of the horse's voxels are
//    BODIES (the handler's torso, legs, arms); a body reachable from the horse through thin
//    paths shorter than `min_bridge_length` that reach it across at least `min_contact_width` is
//    a piece of the horse cut off by a thin ring and is merged back.
//  - The remaining voxels (thin ones and small thick pieces) form groups. A group that touches
//    only the horse is kept (ears, tail, lower legs); one that touches only bodies is removed
//    with them; one that touches both is a BRIDGE: its voxels within `path_slack` of the
//    shortest horse-to-body path, and those nearer a body than the horse, are removed. One that
//    touches neither is a piece on its own: kept within `detached_distance` of the horse, else
//    removed (on sparse frames a handler's leg can lose its link to the torso).
//  - Where a bridge enters the horse the rope's last centimetres look thick (their neighbourhood
//    includes the head): a cylinder fitted to the bridge's end is extended into the horse by
//    `shape_radius` plus a voxel, and the points inside it are removed; a few rounds of growth
//    from the removed rope points then take what the rope's last bend left outside the cylinder.
//  - With a prior, finally, every voxel farther than `prior_margin` from the prior is removed.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

// A previous registration of the same sequence, in the scan's frame (metres).
struct PriorSurface {
  Eigen::MatrixX3d vertices;  // V x 3.
  Eigen::MatrixX3i faces;     // F x 3 indices into vertices; 0 rows: the vertices are used alone.
};

struct HandlerOptions {
  // Edge of the analysis voxels (metres). About the rope's diameter: its voxels then line up
  // along its axis. Smaller costs time (voxels grow as 1 / edge^2) without a better cut.
  double voxel_size = 0.02;
  // Radius (metres) of the neighbourhood whose shape classifies a voxel. About twice the
  // rope's diameter: larger radii make the rope more line-like but its stub longer.
  double shape_radius = 0.04;
  // A neighbourhood is a line when sigma_2 < thin_ratio * sigma_1 (principal standard deviations).
  // A 2 cm rope seen through a 4 cm ball gives about 0.3; a sheet 1; a sheet's border 0.53.
  double thin_ratio = 0.4;
  // ... and sigma_2 < thin_width (metres): the largest rope half-thickness recognised.
  double thin_width = 0.01;
  // Voxels are neighbours when their centroids are closer than this (metres): a little above
  // the diagonal of a voxel, so that diagonal neighbours on a sparse surface link.
  double adjacency_radius = 0.035;
  // A thick component with at least this fraction of the horse's voxels is a body of its own.
  double min_body_fraction = 0.03;
  // A body joined to the horse by a thin path shorter than this (metres) is part of the horse.
  // Handlers stand 0.5 m or more from the horse, so their ropes are longer.
  double min_bridge_length = 0.15;
  // ... and only when the body's voxels that such short paths reach span at least this (metres,
  // bounding-box diagonal): a thin ring around a leg touches it all around, a lead rope held by a
  // hand within min_bridge_length of the horse (the simulator's handlers keep only 5 cm of
  // clearance) touches it across the rope's width and the hand's.
  double min_contact_width = 0.08;
  // A piece of the cluster linked (through voxels within `adjacency_radius`) to neither the
  // horse nor a body is removed when no voxel of it comes within this distance (metres) of the
  // horse. On sparse frames (60k raw points) a handler's leg, hidden from the pods where it meets
  // the torso, is such a piece 0.6-1.2 m away, and so are single handler voxels; the horse's own
  // cut-off pieces (hoof and ear tips behind a gap) lie within 0.12 m (docs/BENCHMARKS.md,
  // "Cleaning"). Handlers stand 0.5 m or more from the horse.
  double detached_distance = 0.25;
  // Bridge voxels within this (metres) of the shortest horse-to-body path are removed.
  double path_slack = 0.03;
  // Length (metres) of the bridge's end used to fit the stub cylinder.
  double stub_fit_length = 0.06;
  // Radial margin (metres) added to the fitted rope radius when removing the stub.
  double stub_margin = 0.004;
  // After the stub cylinder, rounds of growth from the removed rope points take the points near
  // the bridge's end within `stub_growth_radius` (metres) of a point removed in the round before:
  // they follow the rope's last bend into the head. Each round also takes about a radius of head
  // surface around the contact, so keep rounds * radius near the rope's diameter.
  int stub_growth_rounds = 2;
  double stub_growth_radius = 0.012;
  // With a prior: distance (metres) from the prior surface within which points may be horse.
  // Covers the motion between the prior's frame and this one.
  double prior_margin = 0.08;
};

// Why remove_handler removed a point.
enum class HandlerRemoval : unsigned char { None, Body, Bridge, Stub, Detached, Prior };

struct HandlerResult {
  std::vector<int> kept;                // Ascending indices of the input points that remain.
  std::vector<HandlerRemoval> removal;  // Per input point.
  int bodies = 0;                       // Bodies found besides the horse (a handler).
  int bridges = 0;                      // Groups joining the horse to a body (lead ropes).
  int thin_voxels = 0;                  // Voxels classified thin.
  int voxels = 0;                       // Analysis voxels.
  int removed_bodies = 0;               // Points of bodies and of groups touching only bodies.
  int removed_bridges = 0;              // Points of bridges.
  int removed_stubs = 0;                // Points removed where a bridge enters the horse.
  int removed_detached = 0;             // Points of pieces linked to neither horse nor body, far from the horse.
  int removed_by_prior = 0;             // Points farther than prior_margin from the prior.
  bool used_prior = false;
  double seconds = 0.0;
};

// Removes the handler and lead rope from `cluster` (the horse's cluster, possibly joined to its
// handler). `prior` may be null. `threads` run the neighbourhood analysis (model::resolve_threads:
// <= 0 means all cores). Never throws on content; an empty cluster gives an empty result.
// Throws varen::Error when `prior` has a face index out of range.
HandlerResult remove_handler(const model::PointCloud& cluster, const HandlerOptions& options = {},
                             const PriorSurface* prior = nullptr, int threads = 0);

// Points on `surface` no farther apart than about `spacing` (metres): its vertices plus
// barycentric samples of every face larger than `spacing`. Throws varen::Error on a face index
// out of range.
Eigen::MatrixX3d sample_surface(const PriorSurface& surface, double spacing);

}  // namespace varen::cleaning
