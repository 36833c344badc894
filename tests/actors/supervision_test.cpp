#include <gtest/gtest.h>

#include "mrs/actors/deterministic_runtime.hpp"
#include "test_actors.hpp"

namespace mrs::actors::testing {
namespace {

using namespace std::chrono_literals;

int ask_count(DeterministicRuntime& rt, const Address<CounterProtocol>& counter) {
  auto out = std::make_shared<AskOutcome>();
  rt.spawn<Asker<CounterProtocol, GetCount>>({}, counter, GetCount{}, Duration{1s}, out);
  rt.run_until_idle();
  EXPECT_TRUE(out->done && out->ok) << out->message;
  return out->value;
}

TEST(SupervisionTest, RestartGivesFreshStateAndKeepsMailboxAndAddress) {
  DeterministicRuntime rt(1);
  auto counter = rt.spawn<Counter>({.name = "counter"});
  counter.send(Increment{3});
  rt.run_until_idle();
  counter.send(Explode{});
  rt.run_until_idle();
  counter.send(Increment{2});
  rt.run_until_idle();
  EXPECT_EQ(ask_count(rt, counter), 2);  // the 3 died with the old instance
  const auto m = counter.ref().metrics();
  EXPECT_EQ(m.failures, 1U);
  EXPECT_EQ(m.restarts, 1U);
  EXPECT_FALSE(m.stopped);
}

struct Bad {
  using Reply = int;
};
using BadProtocol = std::variant<Bad>;
struct Failing : Actor<BadProtocol> {
  int on(Bad) { throw std::logic_error("cannot"); }
};

TEST(SupervisionTest, RequestToAFailingHandlerGetsAnErrorReplyAtOnce) {
  DeterministicRuntime rt(1);
  auto f = rt.spawn<Failing>({});
  auto out = std::make_shared<AskOutcome>();
  rt.spawn<Asker<BadProtocol, Bad>>({}, f, Bad{}, Duration{10s}, out);
  rt.run_until_idle();
  ASSERT_TRUE(out->done);
  EXPECT_EQ(out->error, ErrorCode::kHandlerFailed);
  EXPECT_NE(out->message.find("cannot"), std::string::npos);
  EXPECT_EQ(rt.now(), Duration{0});
}

TEST(SupervisionTest, StopPolicyStopsAndTellsMonitors) {
  DeterministicRuntime rt(2);
  auto log = std::make_shared<std::vector<std::string>>();
  auto counter =
      rt.spawn<Counter>({.name = "fragile", .supervision = {.policy = FailurePolicy::kStop}});
  auto watcher = rt.spawn<Lifecycle>({}, "w", log);
  watcher.send(Watch{counter.ref()});
  rt.run_until_idle();
  counter.send(Explode{});
  rt.run_until_idle();
  EXPECT_TRUE(counter.ref().metrics().stopped);
  ASSERT_EQ(log->size(), 2U);
  EXPECT_NE((*log)[1].find("w:down 1 stopped by its supervisor"), std::string::npos);
}

TEST(SupervisionTest, TooManyRestartsEscalateToTheRoot) {
  DeterministicRuntime rt(3);
  auto counter =
      rt.spawn<Counter>({.supervision = {.policy = FailurePolicy::kRestart, .max_restarts = 2}});
  for (int i = 0; i < 3; ++i) {
    counter.send(Explode{});
    rt.run_until_idle();
  }
  const auto m = counter.ref().metrics();
  EXPECT_EQ(m.restarts, 2U);
  EXPECT_TRUE(m.stopped);
  EXPECT_EQ(rt.escalations(), 1U);
}

TEST(SupervisionTest, RestartWindowForgetsOldRestarts) {
  DeterministicRuntime rt(3);
  auto counter = rt.spawn<Counter>(
      {.supervision = {.policy = FailurePolicy::kRestart, .max_restarts = 1, .window = 1s}});
  for (int i = 0; i < 3; ++i) {
    counter.send(Explode{});
    rt.advance(2s);
  }
  EXPECT_EQ(counter.ref().metrics().restarts, 3U);
  EXPECT_EQ(rt.escalations(), 0U);
}

// A parent that spawns a child on start and records what it is told.
struct SpawnChild {
  FailurePolicy policy;
};
struct KickChild {};
using ParentProtocol = std::variant<SpawnChild, KickChild>;
class Parent : public Actor<ParentProtocol> {
 public:
  explicit Parent(std::shared_ptr<std::vector<std::string>> log) : log_(std::move(log)) {}
  void on(SpawnChild s) {
    child_ = spawn_child<Counter>({.name = "child", .supervision = {.policy = s.policy}});
  }
  void on(KickChild) { child_.send(Explode{}); }
  void on_child_failed(ActorId child, const std::string& what) override {
    log_->push_back("child " + core::to_string(child) + " failed: " + what);
  }

 private:
  std::shared_ptr<std::vector<std::string>> log_;
  Address<CounterProtocol> child_;
};

TEST(SupervisionTest, SupervisorIsToldAndRestartsItsChild) {
  DeterministicRuntime rt(5);
  auto log = std::make_shared<std::vector<std::string>>();
  auto parent = rt.spawn<Parent>({.name = "parent"}, log);
  parent.send(SpawnChild{FailurePolicy::kRestart});
  rt.run_until_idle();
  parent.send(KickChild{});
  rt.run_until_idle();
  ASSERT_EQ(log->size(), 1U);
  EXPECT_NE((*log)[0].find("Explode: boom"), std::string::npos);
  const auto metrics = rt.metrics();
  ASSERT_EQ(metrics.size(), 2U);
  EXPECT_EQ(metrics[1].name, "child");
  EXPECT_EQ(metrics[1].restarts, 1U);
  EXPECT_FALSE(metrics[0].stopped);
}

TEST(SupervisionTest, EscalationFailsTheSupervisorInTurn) {
  DeterministicRuntime rt(5);
  auto log = std::make_shared<std::vector<std::string>>();
  auto parent =
      rt.spawn<Parent>({.name = "parent", .supervision = {.policy = FailurePolicy::kStop}}, log);
  parent.send(SpawnChild{FailurePolicy::kEscalate});
  rt.run_until_idle();
  parent.send(KickChild{});
  rt.run_until_idle();
  const auto metrics = rt.metrics();
  EXPECT_TRUE(metrics[1].stopped);  // the child
  EXPECT_TRUE(metrics[0].stopped);  // the parent, by its own stop policy at the root
  EXPECT_EQ(metrics[0].failures, 1U);
}

TEST(SupervisionTest, StoppingASupervisorStopsItsChildren) {
  DeterministicRuntime rt(6);
  auto log = std::make_shared<std::vector<std::string>>();
  auto parent = rt.spawn<Parent>({}, log);
  parent.send(SpawnChild{FailurePolicy::kRestart});
  rt.run_until_idle();
  parent.ref().stop();
  rt.run_until_idle();
  for (const auto& m : rt.metrics()) EXPECT_TRUE(m.stopped) << m.name;
}

TEST(SupervisionTest, InjectedCrashRestartsTheActor) {
  DeterministicRuntime rt(8);
  auto counter = rt.spawn<Counter>({});
  rt.crash_actor(counter.id(), 2);
  for (int i = 0; i < 3; ++i) counter.send(Increment{});
  rt.run_until_idle();
  EXPECT_EQ(ask_count(rt, counter), 1);  // 1st counted, 2nd crashed, restart, 3rd counted
  EXPECT_EQ(counter.ref().metrics().restarts, 1U);
}

// At-least-once: with redelivery the message that failed reaches the fresh instance, which
// keeps what an earlier instance counted through state its spawn arguments share.
struct Add {
  int n;
};
struct Total {
  using Reply = int;
};
using LedgerProtocol = std::variant<Add, Total>;
struct Ledger : Actor<LedgerProtocol> {
  struct State {
    int total = 0;
    int fail_next = 0;  // throw on this many more Adds (a handler that breaks)
  };
  explicit Ledger(std::shared_ptr<State> state) : state_(std::move(state)) {}
  void on(Add a) {
    if (state_->fail_next > 0) {
      --state_->fail_next;
      throw std::runtime_error("broken");
    }
    state_->total += a.n;
  }
  int on(Total) { return state_->total; }
  std::shared_ptr<State> state_;
};

TEST(SupervisionTest, RedeliveryHandsTheFailedMessageToTheRestartedActor) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    DeterministicRuntime rt(seed);
    auto state = std::make_shared<Ledger::State>();
    auto ledger = rt.spawn<Ledger>({.supervision = {.redeliver_failed = true}}, state);
    for (int i = 1; i <= 10; ++i) ledger.send(Add{i});
    rt.crash_actor(ledger.id(), 4);  // an injected throw before the 4th Add's handler runs
    rt.run_until_idle();
    state->fail_next = 1;  // a handler that throws of itself
    ledger.send(Add{100});
    rt.run_until_idle();
    auto out = std::make_shared<AskOutcome>();
    rt.spawn<Asker<LedgerProtocol, Total>>({}, ledger, Total{}, Duration{1s}, out);
    rt.run_until_idle();
    ASSERT_TRUE(out->done && out->ok) << out->message;
    EXPECT_EQ(out->value, 155) << "seed " << seed;  // nothing lost, nothing twice
    EXPECT_EQ(ledger.ref().metrics().restarts, 2U);
  }
}

TEST(SupervisionTest, AMessageThatAlwaysFailsEscalatesInsteadOfLooping) {
  DeterministicRuntime rt(5);
  auto state = std::make_shared<Ledger::State>();
  state->fail_next = 1000;
  auto ledger =
      rt.spawn<Ledger>({.supervision = {.max_restarts = 3, .redeliver_failed = true}}, state);
  ledger.send(Add{1});
  rt.run_until_idle();
  const auto m = ledger.ref().metrics();
  EXPECT_EQ(m.restarts, 3U);
  EXPECT_EQ(m.failures, 4U);
  EXPECT_TRUE(m.stopped);
}

}  // namespace
}  // namespace mrs::actors::testing
