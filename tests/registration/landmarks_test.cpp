#include "varen/registration/landmarks.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"

namespace varen::registration {
namespace {

class LandmarkFileTest : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (std::filesystem::temp_directory_path() / ("varen_landmarks_" + name)).string();
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& path : paths_) std::filesystem::remove(path);
  }
  std::vector<std::string> paths_;
};

model::BodyModel model_with_landmarks() {
  model::BodyModel model;
  model.name = "test";
  model.landmarks = {{"tail_tip", 3}, {"lear_tip", 7}};
  return model;
}

TEST_F(LandmarkFileTest, ReadsMillimetresAsMetres) {
  const auto path = write("mm.json", R"({"units": "mm", "landmarks": {"tail_tip": [1000, -20.5, 3]}})");
  const Landmarks landmarks = read_landmarks(path);
  ASSERT_EQ(landmarks.size(), 1u);
  EXPECT_NEAR(landmarks.at("tail_tip").x(), 1.0, 1e-12);
  EXPECT_NEAR(landmarks.at("tail_tip").y(), -0.0205, 1e-12);
  EXPECT_NEAR(landmarks.at("tail_tip").z(), 0.003, 1e-12);
}

TEST_F(LandmarkFileTest, ReadsSequenceFramesAndRoundTrips) {
  const auto path = write("seq.json", R"({"frames": {"frame_000120": {"lear_tip": [0.1, 1.7, 0.09]}}})");
  const auto frames = read_sequence_landmarks(path);
  ASSERT_EQ(frames.count("frame_000120"), 1u);
  EXPECT_NEAR(frames.at("frame_000120").at("lear_tip").y(), 1.7, 1e-12);

  const auto out = write("out.json", "");
  write_landmarks(out, frames.at("frame_000120"));
  EXPECT_NEAR(read_landmarks(out).at("lear_tip").z(), 0.09, 1e-12);
}

TEST_F(LandmarkFileTest, WritesMillimetresAndParsesADocumentInMemory) {
  const auto out = write("written_mm.json", "");
  write_landmarks(out, {{"lear_tip", {0.1, 1.7, 0.09}}}, LandmarkUnits::Millimetres);
  const nlohmann::json document = nlohmann::json::parse(read_file(out));
  EXPECT_EQ(document["units"], "mm");
  EXPECT_NEAR(document["landmarks"]["lear_tip"][1].get<double>(), 1700.0, 1e-9);
  EXPECT_NEAR(parse_landmarks(document, "request").at("lear_tip").y(), 1.7, 1e-12);
  EXPECT_THROW(parse_landmarks(nlohmann::json::object(), "request"), Error);
}

TEST_F(LandmarkFileTest, SettingOneFrameKeepsTheFileUnitAndTheOtherFrames) {
  const auto path =
      write("seq_one_frame.json", R"({"units": "mm", "frames": {"a": {"lear_tip": [100.1, 1700.3, 90.7]}}})");
  set_sequence_frame_landmarks(path, "b", {{"tail_tip", {1.0, 0.5, 0.25}}}, LandmarkUnits::Metres);
  const nlohmann::json document = nlohmann::json::parse(read_file(path));
  EXPECT_EQ(document["units"], "mm");
  EXPECT_EQ(document["frames"]["a"]["lear_tip"], nlohmann::json::parse("[100.1, 1700.3, 90.7]"));
  EXPECT_EQ(document["frames"]["b"]["tail_tip"], nlohmann::json::parse("[1000.0, 500.0, 250.0]"));
  const auto created = write("seq_created.json", "");
  std::filesystem::remove(created);
  set_sequence_frame_landmarks(created, "a", {{"tail_tip", {1.0, 0.5, 0.25}}}, LandmarkUnits::Millimetres);
  EXPECT_NEAR(read_sequence_landmarks(created).at("a").at("tail_tip").x(), 1.0, 1e-12);
  EXPECT_EQ(nlohmann::json::parse(read_file(created))["units"], "mm");
}

TEST_F(LandmarkFileTest, UnknownNameIsAnErrorNamingFileKeyAndKnownNames) {
  const auto path = write("unknown.json", R"({"landmarks": {"l_ear_tip": [0, 0, 0]}})");
  const auto model = model_with_landmarks();
  try {
    read_landmarks(path, &model);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("l_ear_tip"), std::string::npos) << message;
    EXPECT_NE(message.find("lear_tip"), std::string::npos) << message;
  }
}

TEST_F(LandmarkFileTest, RejectsBadCoordinatesUnitsAndJson) {
  EXPECT_THROW(read_landmarks(write("two.json", R"({"landmarks": {"tail_tip": [0, 1]}})")), Error);
  EXPECT_THROW(read_landmarks(write("text.json", R"({"landmarks": {"tail_tip": [0, "a", 1]}})")), Error);
  EXPECT_THROW(read_landmarks(write("units.json", R"({"units": "cm", "landmarks": {}})")), Error);
  EXPECT_THROW(read_landmarks(write("broken.json", R"({"landmarks": )")), Error);
  EXPECT_THROW(read_landmarks(write("nokey.json", R"({"points": {}})")), Error);
  EXPECT_THROW(read_landmarks("/nonexistent/varen/landmarks.json"), Error);
}

TEST_F(LandmarkFileTest, UnknownDuplicateAndOverflowingKeysNameFileAndKey) {
  const auto message_of = [](const std::string& path) -> std::string {
    try {
      read_landmarks(path);
    } catch (const Error& error) {
      return error.what();
    }
    return "";
  };
  const auto unknown = write("extra.json", R"({"units": "m", "landmarks": {}, "unit": "mm"})");
  EXPECT_EQ(message_of(unknown), unknown + ": key 'unit': unknown key (known: units, landmarks)");
  const auto duplicate = write("twice.json", R"({"landmarks": {"tail_tip": [0, 0, 0], "tail_tip": [1, 1, 1]}})");
  EXPECT_EQ(message_of(duplicate), duplicate + ": key 'landmarks.tail_tip': duplicate key");
  const auto overflow = write("huge.json", R"({"landmarks": {"tail_tip": [0, 1e400, 0]}})");
  EXPECT_EQ(message_of(overflow).rfind(overflow + ": key 'landmarks.tail_tip[1]': invalid JSON: number overflow", 0),
            0u)
      << message_of(overflow);
  const auto truncated = write("cut.json", R"({"landmarks": {"tail_tip": [0, 1)");
  EXPECT_EQ(message_of(truncated).rfind(truncated + ": key 'landmarks.tail_tip[2]': invalid JSON", 0), 0u)
      << message_of(truncated);
}

}  // namespace
}  // namespace varen::registration
