#pragma once
// A fresh directory under the system temporary directory, removed with its contents when the
// test ends; keeps the model-I/O tests from writing into the source or build tree.

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>

namespace varen::testing {

class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("varen-model-io-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A fixture written by tests/fixtures/npz/make_npz_fixtures.py (real numpy and zipfile).
inline std::string fixture(const std::string& name) {
  return std::string(VAREN_SOURCE_DIR) + "/tests/fixtures/npz/" + name;
}

}  // namespace varen::testing
