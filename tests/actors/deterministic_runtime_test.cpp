#include "mrs/actors/deterministic_runtime.hpp"

#include <gtest/gtest.h>

#include <set>

#include "test_actors.hpp"

namespace mrs::actors::testing {
namespace {

using namespace std::chrono_literals;

TEST(DeterministicRuntimeTest, DeliversMessagesFromOneSenderInOrder) {
  DeterministicRuntime rt(1);
  auto log = std::make_shared<std::vector<Note>>();
  auto rec = rt.spawn<Recorder>({.name = "recorder"}, log);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(rec.send(Note{0, i}), SendStatus::kOk);
  rt.run_until_idle();
  ASSERT_EQ(log->size(), 50U);
  for (int i = 0; i < 50; ++i) EXPECT_EQ((*log)[static_cast<std::size_t>(i)].value, i);
}

// Two senders write to one receiver: every seed keeps each sender's order, and the seeds between
// them produce more than one interleaving.
struct Burst {};
using SenderProtocol = std::variant<Burst>;
class Sender : public Actor<SenderProtocol> {
 public:
  Sender(int tag, Address<RecorderProtocol> to) : tag_(tag), to_(std::move(to)) {}
  void on(Burst) {
    for (int i = 0; i < 5; ++i) to_.send(Note{tag_, i});
  }

 private:
  int tag_;
  Address<RecorderProtocol> to_;
};

struct TwoSendersRun {
  std::vector<Note> received;
  std::uint64_t digest;
};

TwoSendersRun run_two_senders(std::uint64_t seed) {
  DeterministicRuntime rt(seed);
  auto log = std::make_shared<std::vector<Note>>();
  auto rec = rt.spawn<Recorder>({}, log);
  auto a = rt.spawn<Sender>({}, 1, rec);
  auto b = rt.spawn<Sender>({}, 2, rec);
  a.send(Burst{});
  b.send(Burst{});
  rt.run_until_idle();
  return {*log, rt.trace_digest()};
}

TEST(DeterministicRuntimeTest, KeepsFifoPerSenderReceiverPairAndExploresInterleavings) {
  std::set<std::vector<int>> interleavings;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const auto run = run_two_senders(seed);
    ASSERT_EQ(run.received.size(), 10U);
    int next[3] = {0, 0, 0};
    std::vector<int> order;
    for (const auto& n : run.received) {
      EXPECT_EQ(n.value, next[n.from]++) << "seed " << seed;
      order.push_back(n.from);
    }
    interleavings.insert(order);
  }
  EXPECT_GT(interleavings.size(), 10U);
}

TEST(DeterministicRuntimeTest, RequestGetsReply) {
  DeterministicRuntime rt(7);
  auto counter = rt.spawn<Counter>({.name = "counter"});
  counter.send(Increment{5});
  rt.run_until_idle();
  auto out = std::make_shared<AskOutcome>();
  rt.spawn<Asker<CounterProtocol, GetCount>>({}, counter, GetCount{}, Duration{1s}, out);
  rt.run_until_idle();
  ASSERT_TRUE(out->done);
  ASSERT_TRUE(out->ok);
  EXPECT_EQ(out->value, 5);
}

// A responder that answers after a virtual delay, through a Promise.
struct SlowGet {
  using Reply = int;
  Duration delay;
};
using SlowProtocol = std::variant<SlowGet>;
class Slow : public Actor<SlowProtocol> {
 public:
  void on(SlowGet m, Promise<int> p) {
    after(m.delay, [p = std::move(p)]() mutable { p.deliver(42); });
  }
};

TEST(DeterministicRuntimeTest, RequestTimesOutAndTheLateReplyIsDiscardedAndCounted) {
  DeterministicRuntime rt(3);
  auto slow = rt.spawn<Slow>({});
  auto out = std::make_shared<AskOutcome>();
  auto asker =
      rt.spawn<Asker<SlowProtocol, SlowGet>>({}, slow, SlowGet{Duration{2s}}, Duration{1s}, out);
  rt.run_until_idle();
  EXPECT_FALSE(out->done);
  rt.advance(999ms);
  EXPECT_FALSE(out->done);
  rt.advance(1ms);
  ASSERT_TRUE(out->done);
  EXPECT_FALSE(out->ok);
  EXPECT_EQ(out->error, ErrorCode::kTimeout);
  rt.advance(2s);
  const auto m = asker.ref().metrics();
  EXPECT_EQ(m.timeouts, 1U);
  EXPECT_EQ(m.late_replies, 1U);
}

TEST(DeterministicRuntimeTest, PromiseAnswersLaterWithinTimeout) {
  DeterministicRuntime rt(3);
  auto slow = rt.spawn<Slow>({});
  auto out = std::make_shared<AskOutcome>();
  rt.spawn<Asker<SlowProtocol, SlowGet>>({}, slow, SlowGet{Duration{500ms}}, Duration{1s}, out);
  rt.advance(600ms);
  ASSERT_TRUE(out->done);
  ASSERT_TRUE(out->ok);
  EXPECT_EQ(out->value, 42);
}

TEST(DeterministicRuntimeTest, RequestToStoppedActorFailsFastWithoutTimePassing) {
  DeterministicRuntime rt(5);
  auto counter = rt.spawn<Counter>({});
  counter.ref().stop();
  rt.run_until_idle();
  EXPECT_EQ(counter.send(Increment{}), SendStatus::kStopped);
  auto out = std::make_shared<AskOutcome>();
  rt.spawn<Asker<CounterProtocol, GetCount>>({}, counter, GetCount{}, Duration{10s}, out);
  rt.run_until_idle();
  ASSERT_TRUE(out->done);
  EXPECT_FALSE(out->ok);
  EXPECT_EQ(out->error, ErrorCode::kActorStopped);
  EXPECT_EQ(rt.now(), Duration{0});
}

struct Arm {
  Duration after;
};
struct Disarm {};
using TimerProtocol = std::variant<Arm, Disarm>;
class TimerUser : public Actor<TimerProtocol> {
 public:
  explicit TimerUser(std::shared_ptr<std::vector<Duration>> fired) : fired_(std::move(fired)) {}
  void on(Arm a) {
    last_ = after(a.after, [this] { fired_->push_back(now()); });
  }
  void on(Disarm) { cancel_timer(last_); }

 private:
  std::shared_ptr<std::vector<Duration>> fired_;
  std::uint64_t last_ = 0;
};

TEST(DeterministicRuntimeTest, TimersFireOnlyWhenVirtualTimeReachesThem) {
  DeterministicRuntime rt(11);
  auto fired = std::make_shared<std::vector<Duration>>();
  auto t = rt.spawn<TimerUser>({}, fired);
  t.send(Arm{Duration{2s}});
  t.send(Arm{Duration{1s}});
  rt.run_until_idle();
  EXPECT_TRUE(fired->empty());
  rt.advance(1500ms);
  ASSERT_EQ(fired->size(), 1U);
  EXPECT_EQ((*fired)[0], Duration{1s});
  rt.advance(1s);
  ASSERT_EQ(fired->size(), 2U);
  EXPECT_EQ((*fired)[1], Duration{2s});
  EXPECT_EQ(rt.now(), Duration{2500ms});
}

TEST(DeterministicRuntimeTest, CancelledTimerNeverFires) {
  DeterministicRuntime rt(11);
  auto fired = std::make_shared<std::vector<Duration>>();
  auto t = rt.spawn<TimerUser>({}, fired);
  t.send(Arm{Duration{1s}});
  rt.run_until_idle();
  t.send(Disarm{});
  rt.advance(5s);
  EXPECT_TRUE(fired->empty());
}

TEST(DeterministicRuntimeTest, MonitorIsToldWhenPeerStopsOrHasStopped) {
  DeterministicRuntime rt(2);
  auto log = std::make_shared<std::vector<std::string>>();
  auto target = rt.spawn<Counter>({.name = "target"});
  auto watcher = rt.spawn<Lifecycle>({}, "w", log);
  watcher.send(Watch{target.ref()});
  rt.run_until_idle();
  target.ref().stop("done here");
  rt.run_until_idle();
  ASSERT_EQ(log->size(), 2U);
  EXPECT_EQ((*log)[1], "w:down 1 done here");
  watcher.send(Watch{target.ref()});
  rt.run_until_idle();
  ASSERT_EQ(log->size(), 3U);
  EXPECT_EQ((*log)[2], "w:down 1 already stopped");
}

TEST(DeterministicRuntimeTest, SameSeedGivesSameDigestAndSeedsDiffer) {
  auto run = [](std::uint64_t seed) { return run_two_senders(seed).digest; };
  EXPECT_EQ(run(42), run(42));
  std::set<std::uint64_t> digests;
  for (std::uint64_t s = 0; s < 20; ++s) digests.insert(run(s));
  EXPECT_GT(digests.size(), 5U);
}

TEST(DeterministicRuntimeTest, DroppedRequestTimesOut) {
  DeterministicRuntime rt(9);
  auto counter = rt.spawn<Counter>({});
  rt.drop_message({.to = counter.id(), .type = "GetCount"});
  auto out = std::make_shared<AskOutcome>();
  rt.spawn<Asker<CounterProtocol, GetCount>>({}, counter, GetCount{}, Duration{1s}, out);
  rt.run_until_idle();
  EXPECT_FALSE(out->done);
  rt.advance(1s);
  ASSERT_TRUE(out->done);
  EXPECT_EQ(out->error, ErrorCode::kTimeout);
  EXPECT_EQ(rt.faults_applied(), 1U);
}

TEST(DeterministicRuntimeTest, DelayedMessageArrivesAfterTheDelay) {
  DeterministicRuntime rt(9);
  auto log = std::make_shared<std::vector<Note>>();
  auto rec = rt.spawn<Recorder>({}, log);
  rt.delay_message({.type = "mrs::actors::testing::Note", .nth = 1}, Duration{3s});
  rec.send(Note{0, 1});
  rec.send(Note{0, 2});
  rt.run_until_idle();
  ASSERT_EQ(log->size(), 1U);
  EXPECT_EQ((*log)[0].value, 2);
  rt.advance(3s);
  ASSERT_EQ(log->size(), 2U);
  EXPECT_EQ((*log)[1].value, 1);
}

TEST(DeterministicRuntimeTest, ShutdownStopsActorsInReverseSpawnOrder) {
  auto log = std::make_shared<std::vector<std::string>>();
  {
    DeterministicRuntime rt(4);
    rt.spawn<Lifecycle>({}, "a", log);
    rt.spawn<Lifecycle>({}, "b", log);
    rt.spawn<Lifecycle>({}, "c", log);
    rt.run_until_idle();
    rt.shutdown();
  }
  const std::vector<std::string> expected{"a:start", "b:start", "c:start",
                                          "c:stop",  "b:stop",  "a:stop"};
  EXPECT_EQ(*log, expected);
}

TEST(DeterministicRuntimeTest, ShutdownDrainsOrDropsQueuedMessages) {
  for (const bool drain : {true, false}) {
    DeterministicRuntime rt(4);
    auto counter = rt.spawn<Counter>({});
    for (int i = 0; i < 10; ++i) counter.send(Increment{});
    rt.shutdown(drain);
    const auto m = counter.ref().metrics();
    EXPECT_TRUE(m.stopped);
    // Without draining, what was not yet delivered when the stop arrived is dropped and counted.
    EXPECT_EQ(m.handled + m.dropped_on_stop, 10U);
    if (drain) {
      EXPECT_EQ(m.handled, 10U);
    }
    EXPECT_EQ(counter.send(Increment{}), SendStatus::kStopped);
  }
}

}  // namespace
}  // namespace mrs::actors::testing

namespace mrs::actors::testing {
namespace {

// Counts messages and records, each time its mailbox runs empty, how many it handled since.
class Batcher : public Actor<CounterProtocol> {
 public:
  explicit Batcher(std::shared_ptr<std::vector<int>> batches) : batches_(std::move(batches)) {}
  void on(Increment) { ++since_; }
  int on(GetCount) const { return since_; }
  void on(Explode) {}
  void on_drained() override {
    if (since_ > 0) batches_->push_back(since_);
    since_ = 0;
  }

 private:
  std::shared_ptr<std::vector<int>> batches_;
  int since_ = 0;
};

TEST(DeterministicRuntimeTest, OnDrainedRunsWhenTheMailboxRunsEmpty) {
  DeterministicRuntime rt(1);
  auto batches = std::make_shared<std::vector<int>>();
  auto b = rt.spawn<Batcher>({}, batches);
  rt.run_until_idle();
  for (int i = 0; i < 10; ++i) b.send(Increment{});
  rt.run_until_idle();
  b.send(Increment{});
  rt.run_until_idle();
  EXPECT_EQ(*batches, (std::vector<int>{10, 1}));
}

}  // namespace
}  // namespace mrs::actors::testing
