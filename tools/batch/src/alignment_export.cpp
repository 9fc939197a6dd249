#include "varen/tools/batch/alignment_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/npz.h"
#include "varen/model/model_frame.h"

namespace varen::tools {
namespace {

NdArray float32_points(const std::vector<ExportFrame>& frames, int scan_points) {
  NdArray array;
  array.dtype = DType::Float32;
  array.shape = {static_cast<std::int64_t>(frames.size()), scan_points, 3};
  array.data.resize(frames.size() * static_cast<size_t>(scan_points) * 3 * sizeof(float));
  unsigned char* out = array.data.data();
  for (const ExportFrame& frame : frames) {
    // Row-major copy; the bytes of a little-endian float are what NumPy's <f4 expects.
    const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> rows = frame.scan_points;
    std::memcpy(out, rows.data(), static_cast<size_t>(rows.size()) * sizeof(float));
    out += static_cast<size_t>(rows.size()) * sizeof(float);
  }
  return array;
}

std::string number_field(double value, int digits) {
  if (!std::isfinite(value)) return "";
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ";") + item;
  return out;
}

}  // namespace

void write_alignments_npz(const std::string& path, const std::vector<ExportFrame>& frames, int scan_points,
                          const model::BodyModel& model, const Eigen::MatrixX3d* personal_shape) {
  const auto count = static_cast<Eigen::Index>(frames.size());
  const int B = model.num_betas(), J = model.num_joints();
  std::set<std::string> flag_set;
  for (const ExportFrame& frame : frames) flag_set.insert(frame.flags.begin(), frame.flags.end());
  const std::vector<std::string> flag_names(flag_set.begin(), flag_set.end());
  if (flag_names.size() > 8) throw file_error(path, "more than 8 quality flag names do not fit the uint8 'flags' mask");

  Eigen::MatrixXd betas = Eigen::MatrixXd::Zero(count, B), global_orient(count, 3), body_pose(count, 3 * (J - 1)),
                  transl(count, 3), flags = Eigen::MatrixXd::Zero(count, 1);
  std::vector<std::string> names;
  for (Eigen::Index f = 0; f < count; ++f) {
    const ExportFrame& frame = frames[static_cast<size_t>(f)];
    if (frame.scan_points.rows() != scan_points)
      throw file_error(path, "frame '" + frame.name + "' has " + std::to_string(frame.scan_points.rows()) +
                                 " scan points, expected " + std::to_string(scan_points));
    if (frame.params.betas.size() > B || frame.params.body_pose.rows() != J - 1)
      throw file_error(path, "frame '" + frame.name + "': params do not fit model '" + model.name + "'");
    names.push_back(frame.name);
    // In the model's own frame, like params.json (model_frame.h).
    const model::Params own = model::params_in_own_frame(model, frame.params);
    betas.row(f).head(own.betas.size()) = own.betas.transpose();
    global_orient.row(f) = own.global_orient.transpose();
    transl.row(f) = own.transl.transpose();
    for (int j = 0; j < J - 1; ++j) body_pose.block<1, 3>(f, 3 * j) = own.body_pose.row(j);
    int mask = 0;
    for (const std::string& flag : frame.flags)
      mask |= 1 << (std::find(flag_names.begin(), flag_names.end(), flag) - flag_names.begin());
    flags(f, 0) = mask;
  }
  NdArray flag_array = NdArray::from_matrix(flags, DType::UInt8);
  flag_array.shape = {count};
  std::map<std::string, NdArray> arrays;
  arrays["frame_names"] = NdArray::from_strings(names);
  arrays["betas"] = NdArray::from_matrix(betas);
  arrays["global_orient"] = NdArray::from_matrix(global_orient);
  arrays["body_pose"] = NdArray::from_matrix(body_pose);
  arrays["transl"] = NdArray::from_matrix(transl);
  arrays["scan_points"] = float32_points(frames, scan_points);
  arrays["flags"] = flag_array;
  arrays["flag_names"] = NdArray::from_strings(flag_names);
  if (personal_shape && personal_shape->rows() != model.num_vertices())
    throw file_error(path, "the personal shape has " + std::to_string(personal_shape->rows()) +
                               " rows, expected the model's " + std::to_string(model.num_vertices()) + " vertices");
  Eigen::MatrixXd own_personal_shape = Eigen::MatrixXd::Zero(model.num_vertices(), 3);
  if (personal_shape)
    own_personal_shape = model.own_to_canonical.isIdentity(0.0) ? Eigen::MatrixXd(*personal_shape)
                                                                : Eigen::MatrixXd(*personal_shape * model.own_to_canonical);
  arrays["personal_shape"] = NdArray::from_matrix(own_personal_shape);
  write_npz(path, arrays);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

void write_sequence_summary_csv(const std::string& path, const std::vector<SummaryRow>& rows) {
  std::ostringstream csv;
  csv << "frame,status,reason,flags,exported,scan_to_mesh_mean_mm,scan_to_mesh_p95_mm,mesh_to_scan_mean_mm,"
         "mesh_to_scan_p95_mm,seconds,withheld\n";
  for (const SummaryRow& row : rows) {
    csv << csv_field(row.frame) << "," << row.status << "," << csv_field(row.reason) << ","
        << csv_field(joined(row.flags)) << "," << (row.exported ? 1 : 0) << ","
        << number_field(row.scan_to_mesh_mean, 3) << "," << number_field(row.scan_to_mesh_p95, 3) << ","
        << number_field(row.mesh_to_scan_mean, 3) << "," << number_field(row.mesh_to_scan_p95, 3) << ","
        << number_field(row.seconds, 3) << "," << csv_field(joined(row.withheld)) << "\n";
  }
  write_file_atomically(path, csv.str());
}

}  // namespace varen::tools
