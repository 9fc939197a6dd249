#include "varen/model/io/cpython_set_order.h"

#include <string>

#include "varen/model/error.h"

namespace varen::model {
namespace {

constexpr std::size_t kMinSize = 8;       // PySet_MINSIZE
constexpr std::size_t kLinearProbes = 9;  // LINEAR_PROBES
constexpr int kPerturbShift = 5;          // PERTURB_SHIFT
constexpr std::int64_t kEmpty = -1;
constexpr std::int64_t kHashModulus = (std::int64_t{1} << 61) - 1;  // _PyHASH_MODULUS on 64-bit builds.

// A CPython set of ints with no deletions (so no dummy slots): a key's hash is the key.
class IntSet {
 public:
  IntSet() : table_(kMinSize, kEmpty) {}

  void add(std::int64_t key) {
    const std::size_t slot = find_slot(table_, key);
    if (table_[slot] == key) return;
    table_[slot] = key;
    ++used_;
    const std::size_t mask = table_.size() - 1;
    if (used_ * 5 >= mask * 3) resize(used_ > 50000 ? used_ * 2 : used_ * 4);
  }

  bool contains(std::int64_t key) const { return table_[find_slot(table_, key)] == key; }

  std::size_t size() const { return used_; }

  // Keys in slot order: CPython's iteration order.
  std::vector<std::int64_t> keys() const {
    std::vector<std::int64_t> out;
    out.reserve(used_);
    for (const std::int64_t key : table_)
      if (key != kEmpty) out.push_back(key);
    return out;
  }

 private:
  // The slot holding `key`, or the empty slot where CPython would put it.
  static std::size_t find_slot(const std::vector<std::int64_t>& table, std::int64_t key) {
    const std::size_t mask = table.size() - 1;
    auto perturb = static_cast<std::size_t>(key);
    std::size_t i = static_cast<std::size_t>(key) & mask;
    while (true) {
      const std::size_t probes = i + kLinearProbes <= mask ? kLinearProbes : 0;
      for (std::size_t j = 0; j <= probes; ++j) {
        const std::int64_t entry = table[i + j];
        if (entry == kEmpty || entry == key) return i + j;
      }
      perturb >>= kPerturbShift;
      i = (i * 5 + 1 + perturb) & mask;
    }
  }

  // set_table_resize: smallest power of two above `min_used`, keys reinserted in slot order.
  void resize(std::size_t min_used) {
    std::size_t size = kMinSize;
    while (size <= min_used) size <<= 1;
    std::vector<std::int64_t> table(size, kEmpty);
    for (const std::int64_t key : table_)
      if (key != kEmpty) table[find_slot(table, key)] = key;
    table_.swap(table);
  }

  std::vector<std::int64_t> table_;
  std::size_t used_ = 0;
};

IntSet make_set(const std::vector<std::int64_t>& values) {
  IntSet set;
  for (const std::int64_t value : values) {
    if (value < 0 || value >= kHashModulus)
      throw Error("set order emulation: value " + std::to_string(value) + " is outside [0, 2^61 - 1)");
    set.add(value);
  }
  return set;
}

}  // namespace

std::vector<std::int64_t> cpython_set_order(const std::vector<std::int64_t>& values) { return make_set(values).keys(); }

std::vector<std::int64_t> cpython_set_intersection_order(const std::vector<std::int64_t>& a,
                                                         const std::vector<std::int64_t>& b) {
  const IntSet left = make_set(a);
  const IntSet right = make_set(b);
  // set_intersection(so=left, other=right) swaps so that `other` is the smaller one.
  const IntSet& iterated = right.size() > left.size() ? left : right;
  const IntSet& probed = right.size() > left.size() ? right : left;
  IntSet result;
  for (const std::int64_t key : iterated.keys())
    if (probed.contains(key)) result.add(key);
  return result.keys();
}

}  // namespace varen::model
