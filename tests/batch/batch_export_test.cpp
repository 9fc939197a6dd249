// The per-sequence training export (alignments.npz) and summary.csv of `varen register`.

#include <gtest/gtest.h>

#include "batch/batch_fixture.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/npz.h"
#include "varen/tools/batch/alignment_export.h"
#include "varen/tools/batch/export_screening.h"

namespace varen::tools {
namespace {

using testing::BatchScratch;
namespace batch_fs = std::filesystem;

ExportFrame frame(const model::BodyModel& model, const std::string& name, double value, int points) {
  ExportFrame out;
  out.name = name;
  out.params = model::Params::zero(model);
  out.params.betas.setConstant(value);
  out.params.global_orient << value, 2 * value, 3 * value;
  out.params.transl << -value, 0.5, 1.0 / 3.0;
  out.params.body_pose.setConstant(value / 10);
  out.params.body_pose(1, 2) = 0.7;
  out.scan_points = Eigen::MatrixX3f::Random(points, 3);
  return out;
}

TEST(BatchExport, AlignmentsHoldEveryFrameRowWithNumpyShapesAndTypes) {
  const model::BodyModel& model = testing::batch_model();
  BatchScratch dir("export");
  std::vector<ExportFrame> frames = {frame(model, "frame_000000", 0.25, 40), frame(model, "frame_000007", -0.5, 40)};
  frames[1].flags = {"low_coverage"};
  write_alignments_npz(dir.file("a.npz"), frames, 40, model);
  const std::map<std::string, NdArray> arrays = read_npz(dir.file("a.npz"));
  const int B = model.num_betas(), J = model.num_joints();

  EXPECT_EQ(arrays.at("frame_names").to_strings(), (std::vector<std::string>{"frame_000000", "frame_000007"}));
  EXPECT_EQ(arrays.at("betas").shape, (std::vector<std::int64_t>{2, B}));
  EXPECT_EQ(arrays.at("body_pose").shape, (std::vector<std::int64_t>{2, 3 * (J - 1)}));
  EXPECT_EQ(arrays.at("scan_points").dtype, DType::Float32);
  EXPECT_EQ(arrays.at("scan_points").shape, (std::vector<std::int64_t>{2, 40, 3}));
  EXPECT_EQ(arrays.at("flags").dtype, DType::UInt8);
  EXPECT_EQ(arrays.at("flag_names").to_strings(), (std::vector<std::string>{"low_coverage"}));
  EXPECT_EQ(arrays.at("flags").to_ints(), (std::vector<std::int64_t>{0, 1}));

  const Eigen::MatrixXd pose = arrays.at("body_pose").to_matrix();
  EXPECT_EQ(pose(0, 5), 0.7);  // joint 2's z: row-major (J-1) x 3 flattened per frame
  EXPECT_EQ(pose(1, 0), -0.05);
  EXPECT_EQ(arrays.at("transl").to_matrix()(0, 2), 1.0 / 3.0);  // float64, exact
  EXPECT_EQ(arrays.at("global_orient").to_matrix()(1, 1), -1.0);
  const std::vector<double> points = arrays.at("scan_points").to_doubles();
  EXPECT_EQ(points[3 * 40 + 3 * 5 + 1], static_cast<double>(frames[1].scan_points(5, 1)));
}

TEST(BatchExport, NoFramesGivesEmptyArraysOfTheRightWidth) {
  const model::BodyModel& model = testing::batch_model();
  BatchScratch dir("export-empty");
  write_alignments_npz(dir.file("a.npz"), {}, 40, model);
  const std::map<std::string, NdArray> arrays = read_npz(dir.file("a.npz"));
  EXPECT_EQ(arrays.at("betas").shape, (std::vector<std::int64_t>{0, model.num_betas()}));
  EXPECT_EQ(arrays.at("scan_points").shape, (std::vector<std::int64_t>{0, 40, 3}));
  EXPECT_EQ(arrays.at("frame_names").size(), 0);
}

TEST(BatchExport, AFrameWithAnotherPointCountIsOneErrorAndNoFile) {
  const model::BodyModel& model = testing::batch_model();
  BatchScratch dir("export-bad");
  EXPECT_THROW(write_alignments_npz(dir.file("a.npz"), {frame(model, "f", 0.1, 39)}, 40, model), Error);
  EXPECT_FALSE(batch_fs::exists(dir.file("a.npz")));
}

TEST(BatchExport, SummaryCsvQuotesReasonsAndLeavesMissingDistancesEmpty) {
  BatchScratch dir("csv");
  SummaryRow ok{"frame_000000", "ok", "", {"a", "b"}, true, 1.5, 3.25, 2.0, 4.0, 1.0, {}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SummaryRow failed{"frame_000001", "failed", "scan.ply: bad \"header\", line 2", {}, false, nan, nan, nan, nan, 0.5, {}};
  SummaryRow withheld{"frame_000002", "ok", "", {"fit_misses_scan", "missing_part"}, false, 9.0, 40.0, 8.0, 30.0, 1.0, {}};
  withheld.withheld = {"fit_misses_scan", "missing_part"};
  write_sequence_summary_csv(dir.file("s.csv"), {ok, failed, withheld});
  EXPECT_EQ(read_file(dir.file("s.csv")),
            "frame,status,reason,flags,exported,scan_to_mesh_mean_mm,scan_to_mesh_p95_mm,mesh_to_scan_mean_mm,"
            "mesh_to_scan_p95_mm,seconds,withheld\n"
            "frame_000000,ok,,a;b,1,1.500,3.250,2.000,4.000,1.000,\n"
            "frame_000001,failed,\"scan.ply: bad \"\"header\"\", line 2\",,0,,,,,0.500,\n"
            "frame_000002,ok,,fit_misses_scan;missing_part,0,9.000,40.000,8.000,30.000,1.000,"
            "fit_misses_scan;missing_part\n");
}

TEST(BatchExport, FlaggedFramesAreWithheldUnlessExportFlaggedButShortScansAlways) {
  ExportScreening screening;
  EXPECT_TRUE(withhold_reasons({"ears_missing"}, screening).empty());
  EXPECT_EQ(withhold_reasons({"scan_far_from_mesh", "fit_misses_scan"}, screening),
            (std::vector<std::string>{"scan_far_from_mesh", "fit_misses_scan"}));
  screening.export_flagged = true;
  EXPECT_TRUE(withhold_reasons({"scan_far_from_mesh", "missing_part"}, screening).empty());
  EXPECT_EQ(withhold_reasons({"missing_part", "too_few_points"}, screening),
            (std::vector<std::string>{"too_few_points"}));
}

}  // namespace
}  // namespace varen::tools
