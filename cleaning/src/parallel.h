#pragma once
// Splitting a loop over threads, with the toolkit's one thread-count convention.

#include <algorithm>
#include <thread>
#include <vector>

namespace varen::cleaning::detail {

// The thread count an option value means: <= 0 is all hardware threads.
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Calls body(i) for i in [0, n) on up to `threads` threads, in contiguous blocks. `body` must
// only write to state owned by index i.
template <class Body>
void parallel_for(int n, int threads, const Body& body) {
  const int workers = std::min(resolve_threads(threads), std::max(1, n / 256));
  if (workers <= 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(workers);
  for (int w = 0; w < workers; ++w) {
    const int begin = static_cast<int>(static_cast<long long>(n) * w / workers);
    const int end = static_cast<int>(static_cast<long long>(n) * (w + 1) / workers);
    pool.emplace_back([begin, end, &body] {
      for (int i = begin; i < end; ++i) body(i);
    });
  }
  for (auto& t : pool) t.join();
}

}  // namespace varen::cleaning::detail
