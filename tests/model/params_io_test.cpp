#include "varen/model/io/params_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"

namespace varen::model {
namespace {

namespace fs = std::filesystem;

class ParamsIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() / ("varen_params_io_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  fs::path directory_;
  // 8 joints (7 in body_pose), 6 betas, named "random-small".
  const BodyModel model_ = testing::make_random_model(testing::RandomModelSpec::small());
};

TEST_F(ParamsIoTest, RoundTripIsExact) {
  const Params params = testing::make_random_params(model_, 3);
  write_params(path("p.json"), params, model_);
  const Params read = read_params(path("p.json"), model_);
  EXPECT_EQ(read.global_orient, params.global_orient);
  EXPECT_EQ(read.transl, params.transl);
  EXPECT_EQ(read.body_pose, params.body_pose);
  EXPECT_EQ(read.betas, params.betas);
}

TEST_F(ParamsIoTest, WrittenFileUsesSmplxNamesAndOneJointPerLine) {
  write_params(path("p.json"), Params::zero(model_), model_);
  const std::string text = read_file(path("p.json"));
  const auto document = nlohmann::json::parse(text);
  EXPECT_EQ(document["model"], "random-small");
  EXPECT_EQ(document["betas"].size(), 6u);
  EXPECT_EQ(document["global_orient"].size(), 3u);
  EXPECT_EQ(document["transl"].size(), 3u);
  ASSERT_EQ(document["body_pose"].size(), 7u);
  EXPECT_EQ(document["body_pose"][0].size(), 3u);
  EXPECT_EQ(document["joint_names"][0], "Spine");
  EXPECT_EQ(document["joint_names"][6], "Ear");
  EXPECT_NE(text.find("\n    [0.0,0.0,0.0],\n"), std::string::npos) << text;
}

TEST_F(ParamsIoTest, SmplxFlatBodyPoseBatchesAndMissingKeysRead) {
  const std::string file = write("smplx.json",
                                 R"({"betas": [[0.5, -1]], "global_orient": [[0.1, 0.2, 0.3]],
                                     "body_pose": [[0,0,0, 1,2,3, 0,0,0, 0,0,0, 0,0,0, 0,0,0, 4,5,6]]})");
  const Params params = read_params(file, model_);
  EXPECT_EQ(params.betas, (Eigen::VectorXd(6) << 0.5, -1, 0, 0, 0, 0).finished());
  EXPECT_EQ(params.global_orient, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(params.transl, Eigen::Vector3d::Zero());
  EXPECT_EQ(params.body_pose.row(1), Eigen::RowVector3d(1, 2, 3));
  EXPECT_EQ(params.body_pose.row(6), Eigen::RowVector3d(4, 5, 6));
  EXPECT_EQ(params.body_pose.row(0), Eigen::RowVector3d::Zero());
}

void expect_error(const std::string& file, const BodyModel& model, const std::string& expected) {
  try {
    read_params(file, model);
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(file + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST_F(ParamsIoTest, BadFilesFailNamingTheKey) {
  expect_error(path("missing.json"), model_, "cannot open");
  fs::create_directories(path("folder.json"));
  expect_error(path("folder.json"), model_, "is a directory");
  expect_error(write("broken.json", "{\"betas\": [1,"), model_, "invalid JSON");
  expect_error(write("list.json", "[1, 2]"), model_, "expected a JSON object");
  expect_error(write("typo.json", R"({"body_pos": []})"), model_, "key 'body_pos': unknown key");
  expect_error(write("model.json", R"({"model": "VAREN"})"), model_,
               "key 'model': the parameters are for model 'VAREN', not 'random-small'");
  expect_error(write("betas.json", R"({"betas": [1,2,3,4,5,6,7]})"), model_,
               "key 'betas': has 7 values, but model 'random-small' has 6");
  expect_error(write("text.json", R"({"betas": [1, "two"]})"), model_, "key 'betas[1]': expected a number");
  // What Python's json.dump writes for non-finite floats.
  expect_error(write("nan.json", R"({"betas": [0], "transl": [0, NaN, 0], "body_pose": []})"), model_,
               "key 'transl[1]': invalid JSON");
  expect_error(write("inf.json", R"({"transl": [0, 1e999, 0]})"), model_, "number overflow parsing '1e999'");
  expect_error(write("orient.json", R"({"global_orient": [0, 1]})"), model_,
               "key 'global_orient': expected 3 numbers, got 2");
  expect_error(write("rows.json", R"({"body_pose": [[0,0,0],[0,0,0]]})"), model_,
               "key 'body_pose': expected 7 rows of [x, y, z] or 21 numbers, got 2 rows");
  expect_error(write("flat.json", R"({"body_pose": [0,0,0,0]})"), model_, "got 4 numbers");
  expect_error(write("row.json", R"({"body_pose": [[0,0,0],[0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]})"), model_,
               "key 'body_pose[1]': expected 3 numbers");
  expect_error(write("names.json", R"({"joint_names": ["Spine", "Neck", "Head", "RLeg", "LLeg", "Tail", "Ear"]})"),
               model_, "key 'joint_names': entry 3 is \"RLeg\", but joint 4 of model 'random-small' is 'LLeg'");
  expect_error(write("count.json", R"({"joint_names": ["Spine"]})"), model_, "expected the 7 names of joints 1..7");
}

TEST_F(ParamsIoTest, ParamsThatDoNotFitAreNotWritten) {
  Params params = Params::zero(model_);
  params.body_pose.resize(3, 3);
  EXPECT_THROW(write_params(path("p.json"), params, model_), Error);
  params = Params::zero(model_);
  params.transl.x() = std::nan("");
  EXPECT_THROW(write_params(path("p.json"), params, model_), Error);
  EXPECT_FALSE(fs::exists(path("p.json")));
}

}  // namespace
}  // namespace varen::model
