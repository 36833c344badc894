// The deduction pipeline on real threads (and under TSan): many operators and objects, every
// event accounted for.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <future>
#include <thread>

#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/deduction/task_net_yaml.hpp"
#include "support/collector.hpp"

namespace mrs::deduction {
namespace {

TEST(DeductionPipelineStressTest, FourOperatorThreadsNothingLost) {
  auto tn = load_task_net_file(std::string(MRS_SOURCE_DIR) + "/config/nets/metal_part.yaml");
  ASSERT_TRUE(tn);
  auto db = *TaskDBase::build({*CompiledTaskNet::build(std::move(*tn))});
  actors::ThreadPoolRuntime rt(2);
  constexpr int kOperators = 4;
  constexpr int kObjects = 50;
  constexpr int kRounds = 500;
  // Per operator and round: a valid select/release of each object (a task), plus one release
  // of an object not held (a rejection).
  const std::uint64_t expected = std::uint64_t{kOperators} * kRounds * (kObjects + 1);
  auto [sink, inbox] = testing::collect<core::TaskDescription, core::RejectedEvent>(rt);
  std::promise<void> done;
  inbox->on_each = [&](const auto& in) {
    if (in.size() == expected) done.set_value();
  };
  auto p = spawn_deduction(rt, db, std::make_shared<core::OpenWorld>(), sink, sink);
  for (int o = 0; o < kOperators; ++o) {
    for (int k = 0; k < kObjects; ++k) {
      p.detector.send(core::ObjectCreated{fmt::format("p{}_{}", o, k), "metal_part", false, {}});
    }
  }
  ASSERT_TRUE(rt.wait_idle(std::chrono::seconds(60)));
  auto fut = done.get_future();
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
  ASSERT_TRUE(rt.wait_idle(std::chrono::seconds(60)));
  EXPECT_EQ(inbox->of<core::TaskDescription>().size(),
            std::uint64_t{kOperators} * kRounds * kObjects);
  EXPECT_EQ(inbox->of<core::RejectedEvent>().size(), std::uint64_t{kOperators} * kRounds);
  rt.shutdown();
}

}  // namespace
}  // namespace mrs::deduction
