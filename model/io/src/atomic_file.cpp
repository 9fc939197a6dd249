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
