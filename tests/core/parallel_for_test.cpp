#include "innik/core/parallel.hpp"

#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace innik {
namespace {

TEST(ParallelFor, EveryItemExactlyOnceInRangesOfAtMostGrain) {
  for (int threads : {1, 2, 3, 8}) {
    for (std::int64_t count : {0, 1, 7, 100, 1001}) {
      std::vector<std::atomic<int>> seen(static_cast<std::size_t>(count));
      std::atomic<bool> ranges_ok{true}, workers_ok{true};
      parallel_for(count, threads, 16, [&](int worker, std::int64_t begin, std::int64_t end) {
        if (end - begin < 1 || end - begin > 16) ranges_ok = false;
        if (worker < 0 || worker >= threads) workers_ok = false;
        for (std::int64_t i = begin; i < end; ++i) ++seen[static_cast<std::size_t>(i)];
      });
      EXPECT_TRUE(ranges_ok);
      EXPECT_TRUE(workers_ok);
      for (std::int64_t i = 0; i < count; ++i) {
        ASSERT_EQ(seen[static_cast<std::size_t>(i)], 1)
            << "item " << i << ", " << threads << " threads";
      }
    }
  }
}

TEST(ParallelFor, TheFirstExceptionReachesTheCallerAndStopsTheRest) {
  std::atomic<std::int64_t> done{0};
  try {
    parallel_for(100000, 2, 1, [&](int, std::int64_t begin, std::int64_t) {
      if (begin == 10) throw std::runtime_error("range 10 failed");
      ++done;
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "range 10 failed");
  }
  EXPECT_LT(done, 100000);  // the handing out stopped
}

TEST(ParallelFor, BadArgumentsAreNamed) {
  EXPECT_THROW(parallel_for(10, -1, 1, [](int, std::int64_t, std::int64_t) {}),
               std::invalid_argument);
  EXPECT_THROW(parallel_for(10, 1, 0, [](int, std::int64_t, std::int64_t) {}),
               std::invalid_argument);
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_EQ(resolve_threads(3), 3);
}

}  // namespace
}  // namespace innik
