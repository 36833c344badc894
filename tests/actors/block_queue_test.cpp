// The mailbox queue: FIFO order across blocks, erase in the middle, elements destroyed once
// (ASan reports a leak or a double free).

#include "mrs/actors/detail/block_queue.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <random>
#include <string>

namespace mrs::actors::detail {
namespace {

TEST(BlockQueueTest, BehavesLikeADequeUnderRandomUse) {
  BlockQueue<std::string> q;
  std::deque<std::string> model;
  std::mt19937 rng(7);
  for (int step = 0; step < 200'000; ++step) {
    const auto op = rng() % 100;
    if (op < 55) {  // long strings: every element owns heap memory
      std::string v = "message number " + std::to_string(step) + " with a long tail";
      model.push_back(v);
      q.push_back(std::move(v));
    } else if (op < 96) {
      if (model.empty()) continue;
      ASSERT_EQ(q.front(), model.front());
      q.pop_front();
      model.pop_front();
    } else if (op < 98) {
      std::string v = "put back in front " + std::to_string(step) + " with a long tail";
      model.push_front(v);
      q.push_front(std::move(v));
    } else if (op < 99) {
      if (model.empty()) continue;
      const auto i = rng() % model.size();
      auto it = q.begin();
      for (std::size_t k = 0; k < i; ++k) ++it;
      q.erase(it);
      model.erase(model.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      std::size_t k = 0;
      for (auto& v : q) ASSERT_EQ(v, model[k++]);
      ASSERT_EQ(k, model.size());
    }
    ASSERT_EQ(q.size(), model.size());
  }
  // A burst far beyond the spare blocks, drained, then refilled.
  for (int i = 0; i < 100'000; ++i) q.push_back(std::to_string(i) + " burst element, not short");
  while (q.size() > 10) q.pop_front();
  for (int i = 0; i < 1000; ++i) q.push_back("again " + std::to_string(i) + " and not short");
  EXPECT_EQ(q.size(), 1010U);
  q.clear();
  EXPECT_TRUE(q.empty());
  q.push_back("after clear, long enough to be on the heap");
  EXPECT_EQ(q.front(), "after clear, long enough to be on the heap");
}

}  // namespace
}  // namespace mrs::actors::detail
