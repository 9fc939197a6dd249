// The export-screening and personal-shape keys of the run config (share/configs/register.json): the shipped values,
// and one clear error naming the file and the key for a bad one.

#include <gtest/gtest.h>

#include <cmath>

#include "batch/batch_fixture.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/tools/batch/register_config.h"

namespace varen::tools {
namespace {

using testing::batch_model;
using testing::BatchScratch;

TEST(RegisterConfig, ShipsTheExportScreeningDefaults) {
  const RegisterConfig config = read_register_config("", batch_model());
  const ExportScreening defaults;
  EXPECT_DOUBLE_EQ(config.screening.far_point_distance, defaults.far_point_distance);
  EXPECT_DOUBLE_EQ(config.screening.max_far_fraction, defaults.max_far_fraction);
  EXPECT_EQ(config.screening.withheld_flags, defaults.withheld_flags);
  EXPECT_FALSE(config.screening.export_flagged);
  EXPECT_FALSE(std::isfinite(config.postclean.max_point_distance));
}

TEST(RegisterConfig, ReadsTheScreeningKeysAndNamesABadOne) {
  BatchScratch dir("register-config");
  const std::string path = dir.file("register.json");
  write_file_atomically(path, R"({"far_point_mm": 35, "max_far_fraction": 0.1, "withheld_flags": ["missing_part"],
                                  "export_flagged": true})");
  const RegisterConfig config = read_register_config(path, batch_model());
  EXPECT_DOUBLE_EQ(config.screening.far_point_distance, 0.035);
  EXPECT_DOUBLE_EQ(config.screening.max_far_fraction, 0.1);
  EXPECT_EQ(config.screening.withheld_flags, std::vector<std::string>{"missing_part"});
  EXPECT_TRUE(config.screening.export_flagged);
  // Only the keys that decide a flag in metrics.json change the fingerprint --resume compares.
  write_file_atomically(path, R"({"far_point_mm": 35, "max_far_fraction": 0.1})");
  EXPECT_EQ(read_register_config(path, batch_model()).hash, config.hash);
  write_file_atomically(path, R"({"far_point_mm": 30, "max_far_fraction": 0.1})");
  EXPECT_NE(read_register_config(path, batch_model()).hash, config.hash);

  for (const auto& [text, key] :
       std::vector<std::pair<std::string, std::string>>{{R"({"max_far_fraction": 2})", "max_far_fraction"},
                                                        {R"({"far_point_mm": 0})", "far_point_mm"},
                                                        {R"({"withheld_flags": "missing_part"})", "withheld_flags"}}) {
    write_file_atomically(path, text);
    try {
      read_register_config(path, batch_model());
      ADD_FAILURE() << text << ": no error";
    } catch (const Error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(path), std::string::npos) << message;
      EXPECT_NE(message.find(key), std::string::npos) << message;
    }
  }
}

TEST(RegisterConfig, ReadsThePersonalShapeLandmarkReach) {
  EXPECT_DOUBLE_EQ(read_register_config("", batch_model()).personal_shape_landmark_reach_mm, 40.0);
  BatchScratch dir("register-config-reach");
  const std::string path = dir.file("register.json");
  write_file_atomically(path, R"({"personal_shape_landmark_reach_mm": 0})");
  const RegisterConfig off = read_register_config(path, batch_model());
  EXPECT_DOUBLE_EQ(off.personal_shape_landmark_reach_mm, 0.0);
  // It decides where the frames' landmarks are, so --resume recomputes when it changes.
  write_file_atomically(path, R"({"personal_shape_landmark_reach_mm": 25})");
  EXPECT_NE(read_register_config(path, batch_model()).hash, off.hash);
  write_file_atomically(path, R"({"personal_shape_landmark_reach_mm": -1})");
  try {
    read_register_config(path, batch_model());
    ADD_FAILURE() << "no error";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("personal_shape_landmark_reach_mm"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace varen::tools
