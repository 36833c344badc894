// The session on real threads: the scripted case study, and a live operator that answers the
// session from another thread, as a program on the other end of a pipe does. (Under ASan with
// the unit tests: a TSan build of the whole cell would add minutes to CI's budget; it was run
// by hand when the session was written, and found nothing.)

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>

#include "mrs/session/session.hpp"
#include "support/case_study_operator.hpp"

namespace mrs::session {
namespace {

using mrs::testing::case_study;

std::string state_of(const RunResult& r, const std::string& id) {
  for (const auto& o : r.objects) {
    if (o.id == id) return o.state;
  }
  return "missing";
}

TEST(SessionThreadsTest, TheScriptedCaseStudyOnThreeThreads) {
  RunOptions o;
  o.threads = 3;
  auto r = run(case_study(), o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(exit_code(*r), 0);
  EXPECT_EQ(state_of(*r, "metal_part_1+metal_part_2"), "on pallet_top");
}

/// A live operator on another thread: it hands over its messages one by one and, before
/// the composite's, waits until the session has said the weld was executed.
class Operator final : public OperatorSource {
 public:
  void heard(const nlohmann::json& j) {
    std::lock_guard lock(mu_);
    if (j.value("type", "") == "execution" && j.value("task", 0) == 1) welded_ = true;
    if (j.value("type", "") == "error") ++errors_;
    cv_.notify_all();
  }
  std::optional<Item> next() override {
    std::unique_lock lock(mu_);
    if (step_ == kBeforeWeld.size() + kAfterWeld.size()) return std::nullopt;
    if (step_ == kBeforeWeld.size()) {
      // Bounded: a session that never welds ends the input, and the test fails on its result.
      if (!cv_.wait_for(lock, std::chrono::minutes(5), [&] { return welded_; }))
        return std::nullopt;
    }
    const auto& line =
        step_ < kBeforeWeld.size() ? kBeforeWeld[step_] : kAfterWeld[step_ - kBeforeWeld.size()];
    ++step_;
    return mrs::testing::operator_item(line, step_);
  }
  int errors() {
    std::lock_guard lock(mu_);
    return errors_;
  }

 private:
  const std::vector<std::string> kBeforeWeld = {
      R"({"type":"hello","v":1})",
      R"({"type":"select","object":"metal_part_1"})",
      R"({"type":"drag","object":"metal_part_1","to":"welding_location","offset_m":[0.08,0,0]})",
      R"({"type":"release","object":"metal_part_1"})",
      R"({"type":"robot_available","robot":"robot_3","available":true})",
      R"({"type":"select","object":"metal_part_2"})",
      R"({"type":"drag","object":"metal_part_2","to":"welding_location","offset_m":[-0.08,0,0]})",
      R"({"type":"release","object":"metal_part_2"})",
      R"({"type":"retry","request":7})",  // refused: there is no such request
  };
  const std::vector<std::string> kAfterWeld = {
      R"({"type":"select","object":"metal_part_1+metal_part_2"})",
      R"({"type":"drag","object":"metal_part_1+metal_part_2","to":"pallet_top"})",
      R"({"type":"release","object":"metal_part_1+metal_part_2"})",
      R"({"type":"state"})",
  };
  std::mutex mu_;
  std::condition_variable cv_;
  std::size_t step_ = 0;
  bool welded_ = false;
  int errors_ = 0;
};

TEST(SessionThreadsTest, ALiveOperatorOnAnotherThread) {
  const auto s = case_study();
  Operator op;
  RunOptions o;
  o.threads = 2;
  o.live = &op;
  o.output = [&](const nlohmann::json& j) { op.heard(j); };
  auto r = run(s, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(exit_code(*r), 0);
  EXPECT_EQ(state_of(*r, "metal_part_1+metal_part_2"), "on pallet_top");
  EXPECT_EQ(op.errors(), 1);
  EXPECT_EQ(r->operator_errors, 1u);
  EXPECT_EQ(balance(*r).tasks_done, 2u);
}

}  // namespace
}  // namespace mrs::session
