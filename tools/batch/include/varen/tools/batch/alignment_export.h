#pragma once
// The per-sequence outputs of a batch run, built from the frames' own output files:
//
// alignments.npz (np.load-able; one row per exported frame, in frame order):
//   frame_names    <U  (F,)           frame stems
//   betas          <f8 (F, B)         the prototype's shape (the same row for every frame)
//   global_orient  <f8 (F, 3)         axis-angle, radians
//   body_pose      <f8 (F, 3(J-1))    axis-angles of joints 1..J-1
//   transl         <f8 (F, 3)         metres
//   scan_points    <f4 (F, N, 3)      the frame's cleaned scan (metres), N = the run's scan_points
//   flags          |u1 (F,)           bit k set: the frame carries flag flag_names[k]
//   flag_names     <U  (K,)           K <= 8 quality flag names, sorted
//   personal_shape <f8 (V, 3)         the horse's rest-pose displacements D (metres; zeros without one):
//                                      vertices = LBS(v_template + D + shapedirs betas + correctives)
//
// summary.csv: one row per frame of the sequence (exported or not), columns
//   frame,status,reason,flags,exported,scan_to_mesh_mean_mm,scan_to_mesh_p95_mm,
//   mesh_to_scan_mean_mm,mesh_to_scan_p95_mm,seconds,withheld
// (distances empty for failed frames; flags and withheld joined by ';'; `withheld`: the flags that
// kept an ok frame out of alignments.npz, empty when it is exported or failed; text fields
// CSV-quoted when needed).

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct ExportFrame {
  std::string name;
  model::Params params;
  Eigen::MatrixX3f scan_points;    // N x 3, metres.
  std::vector<std::string> flags;  // Quality flag names the frame carries.
};

// Writes alignments.npz atomically. Throws varen::Error naming `path` when the frames' scans
// differ in size from `scan_points`, params do not fit `model`, more than 8 flag names occur, or
// `personal_shape` (V x 3, metres; nullptr: zeros) does not have the model's V rows.
void write_alignments_npz(const std::string& path, const std::vector<ExportFrame>& frames, int scan_points,
                          const model::BodyModel& model, const Eigen::MatrixX3d* personal_shape = nullptr);

struct SummaryRow {
  std::string frame;
  std::string status;  // "ok" or "failed".
  std::string reason;
  std::vector<std::string> flags;
  bool exported = false;  // In alignments.npz.
  // Millimetres; NaN (an empty cell) for a failed frame, which has no registration to measure.
  double scan_to_mesh_mean = std::numeric_limits<double>::quiet_NaN(),
         scan_to_mesh_p95 = std::numeric_limits<double>::quiet_NaN(),
         mesh_to_scan_mean = std::numeric_limits<double>::quiet_NaN(),
         mesh_to_scan_p95 = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0.0;
  // The flags that kept an ok frame out of alignments.npz (export_screening.h); empty otherwise.
  std::vector<std::string> withheld;
};

// Writes summary.csv atomically.
void write_sequence_summary_csv(const std::string& path, const std::vector<SummaryRow>& rows);

// A CSV field, quoted (with doubled quotes) when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text);

}  // namespace varen::tools
