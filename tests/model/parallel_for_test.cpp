#include "varen/model/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace varen::model {
namespace {

TEST(ResolveThreads, PositiveIsKeptAndZeroMeansEveryCore) {
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_EQ(resolve_threads(-1), resolve_threads(0));
}

TEST(ParallelForChunks, ChunksCoverTheRangeExactlyOnce) {
  for (long long count : {0LL, 1LL, 255LL, 256LL, 1000LL, 1025LL}) {
    for (int threads : {1, 2, 3, 7}) {
      std::vector<int> visits(static_cast<size_t>(count), 0);
      std::atomic<int> chunks{0};
      parallel_for_chunks(
          count, threads,
          [&](long long begin, long long end) {
            ASSERT_LT(begin, end);
            ++chunks;
            for (long long i = begin; i < end; ++i) ++visits[static_cast<size_t>(i)];
          },
          100);
      for (long long i = 0; i < count; ++i)
        EXPECT_EQ(visits[static_cast<size_t>(i)], 1) << count << " " << threads << " " << i;
      EXPECT_LE(chunks.load(), std::max(1, threads));
      EXPECT_LE(static_cast<long long>(chunks.load()), std::max(1LL, count / 100));
    }
  }
}

TEST(ParallelFor, VisitsEveryIndexOnce) {
  std::vector<int> visits(5000, 0);
  parallel_for(5000, 4, [&](long long i) { ++visits[static_cast<size_t>(i)]; });
  for (int v : visits) EXPECT_EQ(v, 1);
}

TEST(ParallelFor, ABodysExceptionReachesTheCaller) {
  EXPECT_THROW(parallel_for(4000, 2,
                            [](long long i) {
                              if (i == 3999) throw std::runtime_error("last index");
                            }),
               std::runtime_error);
}

TEST(ParallelForEachIndex, VisitsEveryIndexOnce) {
  std::vector<std::atomic<int>> visits(37);
  parallel_for_each_index(37, 4, [&](int i) { ++visits[static_cast<size_t>(i)]; });
  for (const std::atomic<int>& v : visits) EXPECT_EQ(v.load(), 1);
}

TEST(ParallelForEachIndex, StopsStartingWorkAfterAFailureAndRethrowsIt) {
  std::atomic<int> started{0};
  try {
    parallel_for_each_index(1000, 1, [&](int i) {
      ++started;
      if (i == 2) throw std::invalid_argument("item 2");
    });
    FAIL() << "expected the item's exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "item 2");
  }
  EXPECT_EQ(started.load(), 3);
}

}  // namespace
}  // namespace varen::model
