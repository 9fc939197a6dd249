#pragma once
// The toolkit's one way of running a loop on several threads (std::thread, no pool): every module's
// `threads` option means the same thing, and an exception thrown by a loop body reaches the caller
// instead of terminating the process. A pipeline step's options carry one `threads`; the steps it
// runs get that count as an argument, not as a field of their own options, so one count reaches
// every step of a call and none overrides another.

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace varen::model {

/// The thread count an option value means: `threads` when positive, else every hardware thread
/// (at least 1).
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Splits [0, count) into at most `resolve_threads(threads)` contiguous chunks of at least
/// `min_chunk` items and calls `body(begin, end)` once per chunk, the calling thread taking the
/// first. Chunks are equal in size, so use it for loops whose items cost about the same. Bodies
/// must write disjoint data. Throws: the first exception a body threw, after every chunk finished.
template <class Body>
void parallel_for_chunks(long long count, int threads, const Body& body, long long min_chunk = 256) {
  const long long chunks =
      std::max(1LL, std::min<long long>(resolve_threads(threads), count / std::max(1LL, min_chunk)));
  if (chunks == 1) {
    if (count > 0) body(0LL, count);
    return;
  }
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto run = [&](long long begin, long long end) {
    try {
      body(begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  for (long long c = 1; c < chunks; ++c) workers.emplace_back(run, count * c / chunks, count * (c + 1) / chunks);
  run(0LL, count / chunks);
  for (std::thread& worker : workers) worker.join();
  if (failure) std::rethrow_exception(failure);
}

/// `parallel_for_chunks` with `body(i)` called for every index i in [0, count).
template <class Body>
void parallel_for(long long count, int threads, const Body& body, long long min_chunk = 256) {
  parallel_for_chunks(
      count, threads,
      [&body](long long begin, long long end) {
        for (long long i = begin; i < end; ++i) body(i);
      },
      min_chunk);
}

/// Calls `work(i)` for i in [0, count) on up to `resolve_threads(threads)` threads, each taking the
/// next index when it is free: for items of very different cost (whole sequences, whole frames).
/// After the first exception no new index is started. Throws: that first exception, after every
/// running item finished.
template <class Work>
void parallel_for_each_index(int count, int threads, const Work& work) {
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (int i = next++; i < count; i = next++) {
      try {
        work(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(resolve_threads(threads), count); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace varen::model
