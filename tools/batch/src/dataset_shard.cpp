#include "varen/tools/batch/dataset_shard.h"

#include <algorithm>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

bool parse_count(const std::string& text, int& value) {
  if (text.empty() || text.size() > 9 || !std::all_of(text.begin(), text.end(), ::isdigit)) return false;
  value = std::stoi(text);
  return true;
}

}  // namespace

Shard parse_shard(const std::string& text, const std::string& field) {
  const size_t slash = text.find('/');
  Shard shard;
  if (slash == std::string::npos || !parse_count(text.substr(0, slash), shard.index) ||
      !parse_count(text.substr(slash + 1), shard.count) || shard.count < 1 || shard.index >= shard.count)
    throw Error(field + ": expected i/N with 0 <= i < N (e.g. 0/4), got '" + text + "'");
  return shard;
}

std::vector<const DatasetSequence*> shard_sequences(const DatasetLayout& layout, const Shard& shard) {
  std::vector<const DatasetSequence*> all;
  for (const DatasetHorse& horse : layout.horses)
    for (const DatasetSequence& sequence : horse.sequences) all.push_back(&sequence);
  std::sort(all.begin(), all.end(),
            [](const DatasetSequence* a, const DatasetSequence* b) { return a->key() < b->key(); });
  std::vector<const DatasetSequence*> selected;
  for (size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(shard.count)) == shard.index) selected.push_back(all[i]);
  return selected;
}

}  // namespace varen::tools
