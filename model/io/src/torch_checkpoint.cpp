#include "varen/model/io/torch_checkpoint.h"

#include <map>

#include "varen/model/error.h"
#include "varen/model/io/pickle_globals.h"
#include "varen/model/io/pickle_reader.h"

namespace varen::model {
namespace {

int storage_item_size(DType dtype) {
  switch (dtype) {
    case DType::Float64:
    case DType::Int64:
      return 8;
    case DType::Float32:
    case DType::Int32:
      return 4;
    default:
      return 1;
  }
}

// The folder prefix ("archive/") of the member data.pkl at depth one.
std::string checkpoint_prefix(const ZipReader& archive) {
  std::string prefix;
  int found = 0;
  for (const auto& member : archive.members()) {
    const std::size_t slash = member.find('/');
    if (slash != std::string::npos && member.substr(slash + 1) == "data.pkl") {
      prefix = member.substr(0, slash + 1);
      ++found;
    }
  }
  if (found == 0)
    throw file_error(archive.name(),
                     "not a PyTorch checkpoint: no '<folder>/data.pkl' member "
                     "(checkpoints from torch < 1.6 must be re-saved with a newer torch)");
  if (found > 1) throw file_error(archive.name(), "more than one '<folder>/data.pkl' member");
  return prefix;
}

}  // namespace

PickleValuePtr read_torch_checkpoint(const std::string& path) { return read_torch_checkpoint(ZipReader(path)); }

PickleValuePtr read_torch_checkpoint(const ZipReader& archive) {
  const std::string& file = archive.name();
  const std::string prefix = checkpoint_prefix(archive);
  if (archive.contains(prefix + "byteorder")) {
    const std::string order = archive.read(prefix + "byteorder");
    if (order != "little")
      throw file_error(file, "checkpoint byte order is '" + order + "'; only little-endian is supported");
  }
  std::map<std::string, PickleValuePtr> storages;
  PickleReadOptions options;
  options.persistent_load = [&](const PickleValue& id) -> PickleValuePtr {
    if (id.kind != PickleKind::Tuple || id.items.size() != 5 || !id.items[0]->is_string() ||
        id.items[0]->text != "storage" || !id.items[2]->is_string())
      throw file_error(file, "persistent id is a " + id.type_name() + ", not ('storage', class, key, location, numel)");
    const std::string key = id.items[2]->text;
    const DType dtype = torch_storage_dtype(*id.items[1], file);
    std::int64_t numel = 0;
    try {
      numel = id.items[4]->as_int("storage '" + key + "' numel");
    } catch (const Error& error) {
      throw file_error(file, error.what());
    }
    auto cached = storages.find(key);
    if (cached != storages.end()) {
      if (cached->second->storage->dtype != dtype || cached->second->storage->numel != numel)
        throw file_error(file, "storage '" + key + "' is referenced with two different types or sizes");
      return cached->second;
    }
    const std::string member = prefix + "data/" + key;
    if (!archive.contains(member)) throw file_error(file, "storage '" + key + "': member '" + member + "' is missing");
    auto bytes = std::make_shared<const std::string>(archive.read(member));
    const int item = storage_item_size(dtype);
    if (numel < 0 || static_cast<std::uint64_t>(numel) > bytes->size() / item)
      throw file_error(file, "storage '" + key + "' declares " + std::to_string(numel) + " elements of " +
                                 std::to_string(item) + " bytes but member '" + member + "' has " +
                                 std::to_string(bytes->size()) + " bytes");
    auto value = make_pickle_value(PickleKind::Storage);
    value->storage = std::make_shared<TorchStorage>();
    value->storage->dtype = dtype;
    value->storage->key = key;
    value->storage->numel = numel;
    value->storage->bytes = std::move(bytes);
    storages.emplace(key, value);
    return value;
  };
  return read_pickle(archive.read(prefix + "data.pkl"), file + ":" + prefix + "data.pkl", options);
}

}  // namespace varen::model
