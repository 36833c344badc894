// The deduction pipeline on real threads (and under TSan): many operators and objects, every
// event accounted for.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <atomic>

#include <future>
#include <thread>

#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace mrs::deduction {
namespace {

class OpenWorld final : public core::EmptyWorld {
 public:
  bool inside_any_workspace(const Eigen::Vector3d&) const override { return true; }
  std::optional<std::string> welding_location_at(const Eigen::Vector3d&) const override {
    return std::nullopt;
  }
  std::vector<std::string> wireframes_at(const std::string&) const override { return {}; }
};

struct Counts {
  std::atomic<std::uint64_t> tasks{0};
  std::atomic<std::uint64_t> rejected{0};
  std::uint64_t expected = 0;
  std::promise<void> done;
};
using CountProtocol = std::variant<core::TaskDescription, core::RejectedEvent>;
class Counter : public actors::Actor<CountProtocol> {
 public:
  explicit Counter(Counts* c) : c_(c) {}
  void on(core::TaskDescription) { bump(c_->tasks); }
  void on(core::RejectedEvent) { bump(c_->rejected); }

 private:
  void bump(std::atomic<std::uint64_t>& n) {
    n.fetch_add(1);
    if (c_->tasks.load() + c_->rejected.load() == c_->expected) c_->done.set_value();
  }
  Counts* c_;
};

TEST(DeductionPipelineStressTest, FourOperatorThreadsNothingLost) {
  auto tn = load_task_net_file(std::string(MRS_SOURCE_DIR) + "/config/nets/metal_part.yaml");
  ASSERT_TRUE(tn);
  auto db = *TaskDBase::build({*CompiledTaskNet::build(std::move(*tn))});
  actors::ThreadPoolRuntime rt(2);
  Counts counts;
  constexpr int kOperators = 4;
  constexpr int kObjects = 50;
  constexpr int kRounds = 500;
  // Per operator and round: a valid select/release of each object (a task), plus one release
  // of an object not held (a rejection).
  counts.expected = std::uint64_t{kOperators} * kRounds * (kObjects + 1);
  auto sink = rt.spawn<Counter>({}, &counts);
  auto p = spawn_deduction(rt, db, std::make_shared<OpenWorld>(), sink, sink);
  for (int o = 0; o < kOperators; ++o) {
    for (int k = 0; k < kObjects; ++k) {
      p.detector.send(core::ObjectCreated{fmt::format("p{}_{}", o, k), "metal_part", false, {}});
    }
  }
  ASSERT_TRUE(rt.wait_idle(std::chrono::seconds(60)));
  auto fut = counts.done.get_future();
  std::vector<std::thread> operators;
  for (int o = 0; o < kOperators; ++o) {
    operators.emplace_back([&, o] {
      const std::string op = fmt::format("op{}", o);
      for (int r = 0; r < kRounds; ++r) {
        for (int k = 0; k < kObjects; ++k) {
          const auto obj = fmt::format("p{}_{}", o, k);
          p.detector.send(
              core::PhysicalEvent{0, 0, op, core::PhysicalEvent::Kind::kSelect, obj, {}});
          p.detector.send(core::PhysicalEvent{0, 0, op, core::PhysicalEvent::Kind::kRelease, obj,
                                              Eigen::Vector3d{0.1, 0.2, 0.0}});
        }
        p.detector.send(core::PhysicalEvent{
            0, 0, op, core::PhysicalEvent::Kind::kRelease, fmt::format("p{}_0", o), {}});
      }
    });
  }
  for (auto& t : operators) t.join();
  fut.wait();
  EXPECT_EQ(counts.tasks.load(), std::uint64_t{kOperators} * kRounds * kObjects);
  EXPECT_EQ(counts.rejected.load(), std::uint64_t{kOperators} * kRounds);
  rt.shutdown();
}

}  // namespace
}  // namespace mrs::deduction
