#pragma once
// Splits [0, count) into at most `threads` contiguous chunks of at least `min_chunk` items and runs
// body(begin, end) on each, on std::threads (the calling thread takes the first chunk). Bodies
// must write disjoint data.

#include <algorithm>
#include <thread>
#include <vector>

namespace varen::registration::detail {

template <class Body>
void parallel_for(long long count, int threads, const Body& body, long long min_chunk = 256) {
  const long long chunks = std::max(1LL, std::min<long long>(threads, count / min_chunk));
  if (chunks == 1) {
    body(0LL, count);
    return;
  }
  std::vector<std::thread> workers;
  const long long step = (count + chunks - 1) / chunks;
  for (long long c = 1; c < chunks; ++c) {
    const long long begin = c * step, end = std::min(count, begin + step);
    if (begin < end) workers.emplace_back([&body, begin, end] { body(begin, end); });
  }
  body(0LL, std::min(count, step));
  for (std::thread& worker : workers) worker.join();
}

}  // namespace varen::registration::detail
