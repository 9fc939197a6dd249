// eval.json and eval.csv: what is written reads back, and the CSV has one row per frame.
#include <gtest/gtest.h>

#include <sstream>

#include "support/batch_out_tree.h"
#include "support/capsule_horse_model.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/tools/evaluation/accuracy_io.h"

namespace {

namespace tools = varen::tools;

tools::EvaluationResult evaluated_tree(const varen::testing::BatchOutTree& tree) {
  static const varen::model::BodyModel horse = varen::testing::make_capsule_horse_model(8);
  varen::model::TriangleMesh mesh;
  mesh.vertices = varen::model::evaluate(horse, varen::model::Params::zero(horse)).vertices;
  mesh.faces = horse.faces;
  tree.write_frame("horse_a", "", "prototype", mesh, mesh.vertices);
  const std::string refined_frame =
      tree.write_frame("horse_a", "walk", "frame_000000", varen::testing::offset_along_normals(mesh, 0.001),
                       mesh.vertices, "ok", "", {"large_residual"});
  varen::model::write_mesh_ply(refined_frame + "/refined.ply", varen::testing::offset_along_normals(mesh, 0.0005));
  std::filesystem::create_directories(tree.root() / "gt" / "horse_a" / "sequences" / "walk");
  varen::model::write_mesh_ply(tree.path("gt/horse_a/sequences/walk/frame_000000.mesh.ply"), mesh);
  tree.write_frame("horse_a", "walk", "frame_000001", mesh, mesh.vertices, "failed", "diverged, fit \"lost\"");
  tools::EvaluationConfig config;
  config.exclude_parts = {"Head"};
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  return tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()), horse, config, options);
}

TEST(EvaluationFiles, JsonReadsBackWhatWasWritten) {
  varen::testing::BatchOutTree tree;
  const tools::EvaluationResult result = evaluated_tree(tree);
  tools::write_evaluation(tree.root().string(), result);
  const tools::EvaluationResult back = tools::read_evaluation_json(tree.path("eval.json"));
  EXPECT_EQ(tools::evaluation_json(back), tools::evaluation_json(result));
  ASSERT_EQ(back.sequences.size(), 1u);
  EXPECT_EQ(back.sequences[0].frames[1].reason, "diverged, fit \"lost\"");
  EXPECT_NEAR(back.sequences[0].frames[0].surface.mesh_to_scan.median, 0.5, 1e-3);
  ASSERT_TRUE(back.sequences[0].frames[0].truth_errors.has_value());
  EXPECT_NEAR(back.sequences[0].frames[0].truth_errors->model_fit.mean, 1.0, 1e-3);
  ASSERT_TRUE(back.sequences[0].frames[0].truth_errors->refined_with_data.has_value());
  EXPECT_NEAR(back.sequences[0].frames[0].truth_errors->refined_with_data->mean, 0.5, 1e-3);
}

TEST(EvaluationFiles, CsvHasAHeaderAndOneRowPerFrame) {
  varen::testing::BatchOutTree tree;
  const tools::EvaluationResult result = evaluated_tree(tree);
  tools::write_evaluation(tree.root().string(), result);
  std::istringstream csv(varen::read_file(tree.path("eval.csv")));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // header, prototype, two frames
  EXPECT_EQ(lines[0].substr(0, 37), "horse,sequence,frame,status,mesh,cham");
  EXPECT_EQ(lines[1].substr(0, 28), "horse_a,,prototype,ok,model,");
  EXPECT_NE(lines[2].find(",large_residual,"), std::string::npos) << lines[2];
  // The refined mesh 0.5 mm, the model fit 1 mm from the truth, side by side, on every vertex
  // (the scan is the truth's vertices, within the 1 cm coverage radius of each).
  EXPECT_NE(lines[2].find(",refined,"), std::string::npos) << lines[2];
  EXPECT_NE(lines[2].find(",1.0000,0.5000,"), std::string::npos) << lines[2];
  // A reason with a comma and quotes is one quoted cell.
  EXPECT_NE(lines[3].find("failed,model,,,,,,,,,,,,,,\"diverged, fit \"\"lost\"\"\""), std::string::npos) << lines[3];
}

TEST(EvaluationFiles, SummaryCsvHasOneRowPerSequenceThenPrototypesAndRun) {
  varen::testing::BatchOutTree tree;
  const tools::EvaluationResult result = evaluated_tree(tree);
  tools::write_evaluation(tree.root().string(), result);
  std::istringstream csv(varen::read_file(tree.path("eval-summary.csv")));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // header, walk, prototypes, run
  EXPECT_EQ(lines[0].substr(0, 32), "horse,sequence,frames,ok_frames,");
  // walk: 2 frames, 1 ok; its one ground-truth frame is refined: model fit 1 mm, refined 0.5 mm,
  // over the subset and where the scan has data (every vertex).
  EXPECT_EQ(lines[1].substr(0, 20), "horse_a,walk,2,1,1,0") << lines[1];
  EXPECT_NE(lines[1].find(",1,1.0000,0.5000,1,1.0000,0.5000,frame_000000,frame_000000"), std::string::npos) << lines[1];
  EXPECT_EQ(lines[2].substr(0, 20), ",prototypes,1,1,0,0.") << lines[2];
  EXPECT_EQ(lines[3].substr(0, 11), ",run,2,1,1,") << lines[3];
}

TEST(EvaluationFiles, MalformedEvalJsonIsAnErrorNamingTheKey) {
  varen::testing::BatchOutTree tree;
  varen::write_file_atomically(tree.path("eval.json"), R"({"subset": {"excluded_parts": [], "vertices": "many"}})");
  try {
    tools::read_evaluation_json(tree.path("eval.json"));
    FAIL() << "no error";
  } catch (const varen::Error& error) {
    EXPECT_NE(std::string(error.what()).find("subset.vertices"), std::string::npos) << error.what();
  }
}

}  // namespace
