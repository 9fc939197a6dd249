#include "varen/model/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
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
  write_stream_atomically(path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw file_error(path, std::string("cannot open: ") + std::strerror(errno));
  // One allocation of the file's size and one read: scans are tens of megabytes, and a
  // stringstream would copy them twice.
  const std::streamoff size = in.tellg();
  if (size < 0) throw file_error(path, "cannot determine the file size");
  std::string content(static_cast<size_t>(size), '\0');
  in.seekg(0);
  in.read(content.data(), size);
  if (in.gcount() != size) throw file_error(path, "read failed");
  return content;
}

}  // namespace varen
