#include "varen/model/io/npz.h"

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/npy.h"
#include "varen/model/io/zip_archive.h"

namespace varen {
namespace {

const std::string kSuffix = ".npy";

std::map<std::string, NdArray> arrays_of(const ZipReader& zip) {
  std::map<std::string, NdArray> arrays;
  for (const std::string& member : zip.members()) {
    if (member.size() <= kSuffix.size() || member.compare(member.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0)
      continue;
    const std::string key = member.substr(0, member.size() - kSuffix.size());
    arrays[key] = parse_npy(zip.read(member), zip.name(), key);
  }
  return arrays;
}

}  // namespace

std::map<std::string, NdArray> read_npz(const std::string& path) { return arrays_of(ZipReader(path)); }

std::map<std::string, NdArray> parse_npz(const std::string& bytes, const std::string& name) {
  return arrays_of(ZipReader(bytes, name));
}

std::string serialize_npz(const std::map<std::string, NdArray>& arrays, bool compress, double min_saving) {
  ZipWriter writer;
  for (const auto& [key, array] : arrays) writer.add(key + kSuffix, serialize_npy(array), compress, min_saving);
  return writer.finish();
}

void write_npz(const std::string& path, const std::map<std::string, NdArray>& arrays, bool compress,
               double min_saving) {
  std::string bytes;
  try {
    bytes = serialize_npz(arrays, compress, min_saving);
  } catch (const Error& error) {
    throw file_error(path, error.what());
  }
  write_file_atomically(path, bytes);
}

}  // namespace varen
