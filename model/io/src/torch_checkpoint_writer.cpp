#include "varen/model/io/torch_checkpoint_writer.h"

#include <filesystem>
#include <map>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/pickle_writer.h"
#include "varen/model/io/zip_archive.h"

namespace varen::model {
namespace {

// torch.save aligns every storage to 64 bytes so that torch.load(mmap=True) can map it.
constexpr std::size_t kStorageAlignment = 64;

}  // namespace

std::string serialize_torch_checkpoint(const PickleValue& root, const std::string& archive_name) {
  if (archive_name.empty() || archive_name.find('/') != std::string::npos)
    throw Error("torch checkpoint: archive name '" + archive_name + "' must be one non-empty folder name");
  std::map<std::string, std::string> storages;  // key -> bytes; std::map gives torch's string order.
  PickleWriteOptions options;
  options.dialect = PickleDialect::TorchSave;
  options.add_storage = [&storages](const NdArray& array) {
    const std::string key = std::to_string(storages.size());
    storages.emplace(key, std::string(array.data.begin(), array.data.end()));
    return key;
  };
  const std::string data = serialize_pickle(root, options);

  const std::string prefix = archive_name + "/";
  ZipWriter zip;
  zip.add_aligned(prefix + "data.pkl", data, kStorageAlignment);
  zip.add_aligned(prefix + "byteorder", "little", kStorageAlignment);
  for (const auto& [key, bytes] : storages) zip.add_aligned(prefix + "data/" + key, bytes, kStorageAlignment);
  zip.add_aligned(prefix + "version", "3\n", kStorageAlignment);
  return zip.finish();
}

void write_torch_checkpoint(const std::string& path, const PickleValue& root) {
  std::string bytes;
  try {
    bytes = serialize_torch_checkpoint(root, std::filesystem::path(path).stem().string());
  } catch (const Error& error) {
    throw file_error(path, error.what());
  }
  write_file_atomically(path, bytes);
}

}  // namespace varen::model
