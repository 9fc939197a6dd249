#include "varen/model/io/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "varen/model/error.h"

namespace varen {

void write_stream_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  try {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw file_error(path, std::string("cannot open for writing: ") + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw file_error(path, "write failed (disk full?)");
    out.close();
    if (std::rename(temporary.c_str(), path.c_str()) != 0)
      throw file_error(path, std::string("cannot rename the temporary file into place: ") + std::strerror(errno));
  } catch (...) {
    std::remove(temporary.c_str());
    throw;
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_stream_atomically(
      path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

namespace {

namespace fs = std::filesystem;

// Throws unless `directory` is absent, or a folder that holds only files `replaceable` accepts.
void check_replaceable(const fs::path& directory, const std::function<bool(const std::string&)>& replaceable) {
  std::error_code error;
  const fs::file_status status = fs::symlink_status(directory, error);
  if (!fs::exists(status)) return;
  if (!fs::is_directory(status)) throw file_error(directory.string(), "exists and is not a folder");
  fs::directory_iterator entries(directory, error);
  if (error) throw file_error(directory.string(), "cannot list the folder: " + error.message());
  for (const auto& entry : entries) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || !replaceable(name))
      throw file_error(directory.string(), "the folder holds '" + name +
                                               "', which this output would not rewrite; write into a new or "
                                               "empty folder");
  }
}

}  // namespace

void write_directory_atomically(const std::string& directory,
                                const std::function<void(const std::string& temporary)>& write,
                                const std::function<bool(const std::string& file_name)>& replaceable) {
  fs::path target = fs::path(directory);
  if (target.filename().empty()) target = target.parent_path();  // "out/" names the folder "out".
  check_replaceable(target, replaceable);
  const std::string pid = std::to_string(::getpid());
  const fs::path temporary = target.string() + ".tmp-" + pid;
  const fs::path previous = target.string() + ".old-" + pid;
  std::error_code error;
  fs::remove_all(temporary, error);
  if (!fs::create_directory(temporary, error))
    throw file_error(target.string(), "cannot create the temporary folder " + temporary.string() + ": " +
                                          (error ? error.message() : std::string("it exists")));
  try {
    write(temporary.string());
    if (fs::exists(target)) {
      fs::rename(target, previous);
      try {
        fs::rename(temporary, target);
      } catch (...) {
        fs::rename(previous, target, error);
        throw;
      }
      fs::remove_all(previous, error);
    } else {
      fs::rename(temporary, target);
    }
  } catch (const fs::filesystem_error& failure) {
    fs::remove_all(temporary, error);
    throw file_error(target.string(),
                     std::string("cannot move the written folder into place: ") + failure.code().message());
  } catch (...) {
    fs::remove_all(temporary, error);
    throw;
  }
}

std::string read_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw file_error(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, std::string("cannot open: ") + std::strerror(errno));
  if (!std::filesystem::is_regular_file(path, error)) {  // A pipe or device: no size to ask for.
    std::ostringstream content;
    content << in.rdbuf();
    if (in.bad()) throw file_error(path, "read failed");
    return content.str();
  }
  // One allocation of the file's size and one read: scans are tens of megabytes, and a
  // stringstream would copy them twice.
  const auto size = std::filesystem::file_size(path, error);
  if (error) throw file_error(path, "cannot determine the file size: " + error.message());
  std::string content(static_cast<size_t>(size), '\0');
  in.read(content.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size))
    throw file_error(path, "read failed (the file changed while being read?)");
  return content;
}

}  // namespace varen
