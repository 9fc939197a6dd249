// Writing models in the official layouts (VAREN download folder, SMPL-family pickle) and reading
// them back with load_model: the arrays and the forward pass survive, the muscle decoders follow
// the reference's vertex order, and what the layouts cannot hold is refused.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "model/scratch_dir.h"
#include "support/default_horse.h"
#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/official_model.h"
#include "varen/model/io/official_model_writer.h"

namespace varen::model {
namespace {

// The random test models' skeletons point nowhere in particular, so their frame is declared.
BodyModel load_canonical(const std::string& path) {
  ModelPreparationOptions options;
  options.axes = "x-forward,y-up";
  return load_prepared_model(path, options).model;
}

namespace fs = std::filesystem;
using testing::ScratchDir;

Eigen::MatrixXd dense(const SparseRowMatrix& m) { return Eigen::MatrixXd(m); }

// Decoder rows of vertex v of muscle i, whatever order the lists have.
std::map<int, Eigen::MatrixXd> rows_by_vertex(const MuscleDeformer& muscles, int i) {
  std::map<int, Eigen::MatrixXd> rows;
  const auto& list = muscles.vertex_lists[static_cast<std::size_t>(i)];
  for (std::size_t r = 0; r < list.size(); ++r)
    rows[list[r]] = muscles.decoders[static_cast<std::size_t>(i)].middleRows(3 * static_cast<Eigen::Index>(r), 3);
  return rows;
}

void expect_same_arrays(const BodyModel& read, const BodyModel& written) {
  EXPECT_EQ(read.v_template, written.v_template);
  EXPECT_EQ(read.faces, written.faces);
  EXPECT_EQ(read.shapedirs, written.shapedirs);
  EXPECT_EQ(dense(read.J_regressor), dense(written.J_regressor));
  EXPECT_EQ(dense(read.lbs_weights), dense(written.lbs_weights));
  EXPECT_EQ(read.parents, written.parents);
  EXPECT_EQ(read.joint_names, written.joint_names);
  EXPECT_EQ(read.parts, written.parts);
  EXPECT_EQ(read.muscle_labels, written.muscle_labels);
}

void expect_same_muscles(const BodyModel& read, const BodyModel& written) {
  ASSERT_TRUE(read.has_muscles());
  const MuscleDeformer& a = *read.muscles;
  const MuscleDeformer& b = *written.muscles;
  EXPECT_EQ(a.A, b.A);
  EXPECT_EQ(a.W_m, b.W_m);
  ASSERT_EQ(a.num_muscles(), b.num_muscles());
  // The read lists are the reference's order; the written model's may be any other.
  EXPECT_EQ(a.vertex_lists, varen_muscle_vertex_lists(written.parts, written.muscle_labels, "written"));
  for (int i = 0; i < a.num_muscles(); ++i) EXPECT_EQ(rows_by_vertex(a, i), rows_by_vertex(b, i)) << "muscle " << i;
}

double max_forward_difference(const BodyModel& a, const BodyModel& b, int cases) {
  double worst = 0.0;
  for (int seed = 0; seed < cases; ++seed) {
    const Params params = testing::make_random_params(a, 100 + static_cast<std::uint32_t>(seed));
    const ModelOutput x = evaluate(a, params);
    const ModelOutput y = evaluate(b, params);
    worst =
        std::max({worst, (x.vertices - y.vertices).cwiseAbs().maxCoeff(), (x.joints - y.joints).cwiseAbs().maxCoeff()});
  }
  return worst;
}

std::string error_of(const std::function<void()>& write) {
  try {
    write();
  } catch (const Error& error) {
    return error.what();
  }
  return "no error";
}

TEST(OfficialModelWriter, VarenLayoutRoundTripsArraysMusclesAndForward) {
  const BodyModel model = testing::make_random_model(testing::RandomModelSpec::varen_layout());
  ScratchDir scratch;
  const std::string folder = scratch.file("VAREN");
  save_varen_download(model, folder);
  EXPECT_TRUE(fs::is_regular_file(folder + "/VAREN.pkl"));
  EXPECT_TRUE(fs::is_regular_file(folder + "/varen.pth"));
  const BodyModel read = load_canonical(folder);
  EXPECT_EQ(read.name, "VAREN");
  expect_same_arrays(read, model);
  expect_same_muscles(read, model);
  EXPECT_LE(max_forward_difference(read, model, 4), 1e-12);
}

TEST(OfficialModelWriter, MuscleListsOutOfSetOrderArePermutedNotScrambled) {
  const BodyModel model = testing::make_random_model(testing::RandomModelSpec::varen_layout());
  const auto reference = varen_muscle_vertex_lists(model.parts, model.muscle_labels, "model");
  int out_of_order = 0;
  for (int i = 0; i < model.muscles->num_muscles(); ++i)
    out_of_order += model.muscles->vertex_lists[static_cast<std::size_t>(i)] != reference[static_cast<std::size_t>(i)];
  ASSERT_GE(out_of_order, 10) << "the test model's lists should not already be in set order";

  const MuscleDeformer ordered = varen_reference_order(model, "out");
  EXPECT_EQ(ordered.vertex_lists, reference);
  for (int i = 0; i < ordered.num_muscles(); ++i)
    EXPECT_EQ(rows_by_vertex(ordered, i), rows_by_vertex(*model.muscles, i));

  // Written unpermuted, a reader would give each vertex another vertex's rows: the forward
  // pass would change. Written by save_varen_download, it does not.
  BodyModel scrambled = model;
  scrambled.muscles->vertex_lists = reference;
  ASSERT_GT(max_forward_difference(scrambled, model, 1), 1e-4);
  ScratchDir scratch;
  save_varen_download(model, scratch.file("VAREN"));
  EXPECT_LE(max_forward_difference(load_canonical(scratch.file("VAREN")), model, 4), 1e-12);
}

TEST(OfficialModelWriter, PickleLayoutRoundTripsPoseBlendShapes) {
  testing::RandomModelSpec spec = testing::RandomModelSpec::small();
  spec.with_muscles = false;
  const BodyModel model = testing::make_random_model(spec);
  ASSERT_TRUE(model.has_pose_blend_shapes());
  ScratchDir scratch;
  save_smpl_pickle(model, scratch.file("HSMAL.pkl"));
  const BodyModel read = load_canonical(scratch.file("HSMAL.pkl"));
  EXPECT_EQ(read.name, "HSMAL");
  expect_same_arrays(read, model);
  EXPECT_EQ(read.posedirs, model.posedirs);
  EXPECT_FALSE(read.has_muscles());
  EXPECT_LE(max_forward_difference(read, model, 4), 1e-12);
}

TEST(OfficialModelWriter, VarenPickleAloneReadsAsAnSmplModelWithLabels) {
  const BodyModel model = testing::make_random_model(testing::RandomModelSpec::varen_layout());
  ScratchDir scratch;
  save_varen_download(model, scratch.file("VAREN"));
  const BodyModel pickle = load_smpl_pickle(scratch.file("VAREN/VAREN.pkl"));
  expect_same_arrays(pickle, model);
  EXPECT_FALSE(pickle.has_muscles());
}

TEST(OfficialModelWriter, RefusesAFileOrAForeignFolderAndLeavesThemAlone) {
  const BodyModel model = testing::make_random_model(testing::RandomModelSpec::varen_layout());
  ScratchDir scratch;
  write_file_atomically(scratch.file("taken"), "not a folder");
  EXPECT_NE(error_of([&] { save_varen_download(model, scratch.file("taken")); }).find("exists and is not a folder"),
            std::string::npos);
  EXPECT_EQ(read_file(scratch.file("taken")), "not a folder");

  fs::create_directories(scratch.file("other"));
  write_file_atomically(scratch.file("other/notes.txt"), "keep");
  const std::string message = error_of([&] { save_varen_download(model, scratch.file("other")); });
  EXPECT_NE(message.find("'notes.txt'"), std::string::npos) << message;
  EXPECT_EQ(read_file(scratch.file("other/notes.txt")), "keep");
  EXPECT_FALSE(fs::exists(scratch.file("other/VAREN.pkl")));

  // An earlier output is replaced, and no temporary folder is left behind.
  save_varen_download(model, scratch.file("VAREN"));
  save_varen_download(model, scratch.file("VAREN/"));
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(scratch.path())) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"VAREN", "other", "taken"}));
}

TEST(OfficialModelWriter, RefusesModelsTheLayoutCannotHold) {
  const BodyModel model = testing::make_random_model(testing::RandomModelSpec::varen_layout());
  ScratchDir scratch;
  const std::string folder = scratch.file("VAREN");

  BodyModel no_part = model;
  no_part.parts.erase("Neck1");
  std::string message = error_of([&] { save_varen_download(no_part, folder); });
  EXPECT_NE(message.find("key 'part2vertices.Neck1'"), std::string::npos) << message;
  EXPECT_NE(message.find(folder), std::string::npos) << message;

  BodyModel no_muscles = model;
  no_muscles.muscles.reset();
  EXPECT_NE(error_of([&] { save_varen_download(no_muscles, folder); }).find("has no muscle deformer"),
            std::string::npos);

  // A muscle vertex on a part VAREN's deformer does not cover (the tail).
  BodyModel off_part = model;
  const int tail_vertex = model.parts.at("Tail3").front();
  off_part.muscle_labels[tail_vertex] = 5;
  auto& list = off_part.muscles->vertex_lists[5];
  list.push_back(tail_vertex);
  Eigen::MatrixXd& decoder = off_part.muscles->decoders[5];
  decoder.conservativeResize(decoder.rows() + 3, Eigen::NoChange);
  decoder.bottomRows(3).setConstant(0.001);
  message = error_of([&] { save_varen_download(off_part, folder); });
  EXPECT_NE(message.find("muscle 5: vertex " + std::to_string(tail_vertex) + " has decoder rows"), std::string::npos)
      << message;

  // A vertex relabelled to another muscle: its decoder rows no longer match the labels.
  BodyModel relabelled = model;
  int moved = 0;
  while (model.muscle_labels[moved] < 0) ++moved;
  relabelled.muscle_labels[moved] = model.muscle_labels[moved] == 1 ? 2 : 1;
  message = error_of([&] { save_varen_download(relabelled, folder); });
  EXPECT_NE(message.find("vertex " + std::to_string(moved) + " "), std::string::npos) << message;

  EXPECT_FALSE(fs::exists(folder));

  EXPECT_NE(error_of([&] { save_smpl_pickle(model, scratch.file("one.pkl")); }).find("has a muscle deformer"),
            std::string::npos);
  BodyModel plain = model;
  plain.muscles.reset();
  EXPECT_NE(error_of([&] { save_smpl_pickle(plain, scratch.file("one.npz")); }).find("extension .pkl"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(scratch.file("one.pkl")));
}

TEST(OfficialModelWriter, DefaultHorseRoundTripsThroughTheVarenLayout) {
  const BodyModel& horse = testing::built_default_horse();
  ScratchDir scratch;
  save_varen_download(horse, scratch.file("VAREN"));
  const BodyModel read = load_canonical(scratch.file("VAREN"));
  expect_same_arrays(read, horse);
  expect_same_muscles(read, horse);
  EXPECT_LE(max_forward_difference(read, horse, 3), 1e-9);
}

}  // namespace
}  // namespace varen::model
