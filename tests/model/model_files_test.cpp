#include "varen/model/io/model_files.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include "model/scratch_dir.h"
#include "varen/model/error.h"

namespace varen::model {
namespace {

using testing::fixture;
using testing::ScratchDir;

const char kDefaultRelative[] = "share/models/horse-default/model.npz";

// Sets or clears VAREN_MODEL for one test and restores the previous value afterwards.
class ScopedModelVariable {
 public:
  explicit ScopedModelVariable(const char* value) {
    if (const char* old = std::getenv("VAREN_MODEL")) previous_ = old;
    if (value) {
      ::setenv("VAREN_MODEL", value, 1);
    } else {
      ::unsetenv("VAREN_MODEL");
    }
  }
  ~ScopedModelVariable() {
    if (previous_) {
      ::setenv("VAREN_MODEL", previous_->c_str(), 1);
    } else {
      ::unsetenv("VAREN_MODEL");
    }
  }

 private:
  std::optional<std::string> previous_;
};

std::string error_of(const std::string& path) {
  try {
    load_model(path);
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(LoadModel, DispatchesNpzByExtensionInAnyCase) {
  ScratchDir dir;
  std::filesystem::copy_file(fixture("tiny_model.npz"), dir.file("TINY.NPZ"));
  EXPECT_EQ(load_model(dir.file("TINY.NPZ")).name, "tiny");
}

TEST(LoadModel, UnsupportedPathsSayWhatIsExpected) {
  ScratchDir dir;
  std::ofstream(dir.file("scan.obj")) << "v 0 0 0\n";
  for (const std::string& path : {dir.file("scan.obj"), dir.file("no_extension")}) {
    const std::string message = error_of(path);
    EXPECT_NE(message.find("unsupported model path " + path), std::string::npos) << message;
    EXPECT_NE(message.find("expected a .npz archive, an SMPL-family .pkl or a VAREN download folder"),
              std::string::npos)
        << message;
  }
}

TEST(LoadModel, MissingNpzNamesTheFile) {
  const std::string message = error_of("/nonexistent/model.npz");
  EXPECT_NE(message.find("/nonexistent/model.npz"), std::string::npos) << message;
}

TEST(DefaultModelPath, EnvironmentVariableWins) {
  ScopedModelVariable variable("/models/custom.npz");
  EXPECT_EQ(default_model_path(), "/models/custom.npz");
  EXPECT_EQ(resolve_model_path(""), "/models/custom.npz");
  EXPECT_EQ(resolve_model_path("given.npz"), "given.npz");
}

TEST(DefaultModelPath, FindInParentsWalksUpToTheFirstMatch) {
  ScratchDir dir;
  const std::filesystem::path model = dir.path() / "build" / kDefaultRelative;
  std::filesystem::create_directories(model.parent_path());
  std::ofstream(model.string()) << "x";
  std::filesystem::create_directories(dir.path() / "build" / "tests" / "deep");
  EXPECT_EQ(find_in_parents((dir.path() / "build" / "tests" / "deep").string(), kDefaultRelative), model.string());
  EXPECT_EQ(find_in_parents((dir.path() / "build").string(), kDefaultRelative), model.string());
  EXPECT_EQ(find_in_parents(dir.path().string(), kDefaultRelative), "");
  EXPECT_EQ(find_in_parents("", kDefaultRelative), "");
}

// Without VAREN_MODEL the result is the built default model (when tools/setup.sh has made it)
// or an error telling the user how to get one.
TEST(DefaultModelPath, FallsBackToTheBuiltModelOrExplainsHowToGetOne) {
  ScopedModelVariable variable(nullptr);
  try {
    const std::string path = default_model_path();
    EXPECT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_NE(path.find(kDefaultRelative), std::string::npos) << path;
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("tools/setup.sh"), std::string::npos) << message;
    EXPECT_NE(message.find("--model"), std::string::npos) << message;
    EXPECT_NE(message.find(kDefaultRelative), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace varen::model
