// The parallel loop (core/parallel_for.h): every index exactly once on any
// thread count, and a body's exception reaches the caller.
#include "core/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace spine {
namespace {

TEST(ParallelFor, RunsEveryIndexExactlyOnceOnAnyThreadCount) {
  for (int threads : {0, 1, 2, 3, 8}) {
    for (int n : {0, 1, 2, 7, 100}) {
      std::vector<std::atomic<int>> calls(static_cast<size_t>(n));
      for (auto& c : calls) c = 0;
      ParallelFor(n, threads, [&](int i) { ++calls[static_cast<size_t>(i)]; });
      for (int i = 0; i < n; ++i) EXPECT_EQ(calls[i], 1) << "threads " << threads << " i " << i;
    }
  }
}

TEST(ParallelFor, UsesSeveralThreadsWhenAskedAndOneWhenNot) {
  // Each body waits until two bodies are running at once (bounded): with
  // two threads both start; with one, the loop stays on the caller.
  std::atomic<int> running{0}, peak{0};
  std::mutex m;
  std::set<std::thread::id> ids;
  ParallelFor(2, 2, [&](int) {
    {
      const std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    }
    const int now = ++running;
    peak = std::max(peak.load(), now);
    for (int k = 0; k < 2000 && running < 2; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    --running;
  });
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_EQ(peak, 2);
  ids.clear();
  ParallelFor(5, 1, [&](int) { ids.insert(std::this_thread::get_id()); });
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(*ids.begin(), std::this_thread::get_id());
}

TEST(ParallelFor, AnExceptionInABodyReachesTheCaller) {
  for (int threads : {1, 2}) {
    std::atomic<int> finished{0};
    EXPECT_THROW(ParallelFor(50, threads,
                             [&](int i) {
                               if (i == 3) throw std::runtime_error("body 3");
                               ++finished;
                             }),
                 std::runtime_error);
    // On one thread the loop stops at the throw: 0, 1 and 2 ran, no more.
    if (threads == 1) {
      EXPECT_EQ(finished, 3);
    }
  }
}

}  // namespace
}  // namespace spine
