// The persistent pool of the training step: every index once, exceptions
// come back, usable again after one.
#include "innik/core/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace innik {
namespace {

TEST(ThreadPool, RunsEveryIndexOnceAndRethrows) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  for (int round = 0; round < 50; ++round) {
    std::vector<std::atomic<int>> hits(3);
    auto count = [&](int i) { hits[i]++; };
    pool.run(count);
    for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  }
  auto fail = [](int i) {
    if (i == 2) throw std::runtime_error("task 2");
  };
  EXPECT_THROW(pool.run(fail), std::runtime_error);
  int calls = 0;
  auto ok = [&](int i) {
    if (i == 0) ++calls;
  };
  pool.run(ok);  // still usable after an exception
  EXPECT_EQ(calls, 1);
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
}

}  // namespace
}  // namespace innik
