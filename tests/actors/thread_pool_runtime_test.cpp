#include "mrs/actors/thread_pool_runtime.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "test_actors.hpp"

namespace mrs::actors::testing {
namespace {

using namespace std::chrono_literals;

// Waits for an outcome without sleeping: the reply callback fulfils a promise.
struct Ask {
  Address<CounterProtocol> target;
  Duration timeout;
  std::shared_ptr<std::promise<Reply<int>>> done;
};
using ClientProtocol = std::variant<Ask>;
class Client : public Actor<ClientProtocol> {
 public:
  void on(Ask a) {
    request(a.target, GetCount{}, a.timeout,
            [done = a.done](Reply<int> r) { done->set_value(std::move(r)); });
  }
};

Reply<int> ask(const Address<ClientProtocol>& client, const Address<CounterProtocol>& target,
               Duration timeout = Duration{10s}) {
  auto done = std::make_shared<std::promise<Reply<int>>>();
  auto future = done->get_future();
  EXPECT_EQ(client.send(Ask{target, timeout, done}), SendStatus::kOk);
  return future.get();
}

TEST(ThreadPoolRuntimeTest, RequestReplyAcrossThreads) {
  ThreadPoolRuntime rt(2);
  auto counter = rt.spawn<Counter>({.name = "counter"});
  auto client = rt.spawn<Client>({.name = "client"});
  for (int i = 0; i < 100; ++i) counter.send(Increment{});
  const auto r = ask(client, counter);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, 100);
}

// Batches what it is sent and flushes the batch when its mailbox runs empty; the first time,
// a message comes while it flushes (it sends it to itself there).
class SelfFeedingBatcher : public Actor<CounterProtocol> {
 public:
  explicit SelfFeedingBatcher(std::shared_ptr<std::atomic<int>> flushed)
      : flushed_(std::move(flushed)) {}
  void on(Increment) { ++batched_; }
  int on(GetCount) const { return batched_; }
  void on(Explode) {}
  void on_drained() override {
    *flushed_ += std::exchange(batched_, 0);
    if (!fed_) {
      fed_ = true;
      self().send(Increment{});
    }
  }

 private:
  std::shared_ptr<std::atomic<int>> flushed_;
  int batched_ = 0;
  bool fed_ = false;
};

TEST(ThreadPoolRuntimeTest, WhatAMessageBatchesIsFlushedEvenWhenItCameDuringTheFlush) {
  // Found by bench_serve: deduction's detector batched the last event of a burst, and it
  // waited (for ever, at the end of a session) because it came while on_drained ran.
  ThreadPoolRuntime rt(2);
  auto flushed = std::make_shared<std::atomic<int>>(0);
  auto b = rt.spawn<SelfFeedingBatcher>({}, flushed);
  b.send(Increment{});
  ASSERT_TRUE(rt.wait_idle(10s));
  EXPECT_EQ(flushed->load(), 2) << "the message sent during on_drained was never flushed";
}

// ---- The next stage runs next: an event goes through a pipeline before older work.

// Writes its name into a log the test owns, then passes the message on (if it has a next).
struct Pass {};
using StageProtocol = std::variant<Pass>;
class Stage : public Actor<StageProtocol> {
 public:
  Stage(std::string name, std::shared_ptr<std::vector<std::string>> log,
        Address<StageProtocol> next)
      : name_(std::move(name)), log_(std::move(log)), next_(std::move(next)) {}
  void on(Pass) {
    log_->push_back(name_);
    if (next_.valid()) next_.send(Pass{});
  }

 private:
  std::string name_;
  std::shared_ptr<std::vector<std::string>> log_;
  Address<StageProtocol> next_;
};

// Holds its thread until the test lets it go, so that the test can queue work behind it.
struct Hold {
  std::shared_future<void> until;
};
using GateProtocol = std::variant<Hold>;
class Gate : public Actor<GateProtocol> {
 public:
  void on(const Hold& h) { h.until.wait(); }
};

TEST(ThreadPoolRuntimeTest, AnEventPassesThroughEveryStageBeforeTheThreadTurnsToOlderWork) {
  ThreadPoolRuntime rt(1);
  auto log = std::make_shared<std::vector<std::string>>();
  auto third = rt.spawn<Stage>({}, "third", log, Address<StageProtocol>{});
  auto second = rt.spawn<Stage>({}, "second", log, third);
  auto first = rt.spawn<Stage>({}, "first", log, second);
  auto other = rt.spawn<Stage>({}, "other", log, Address<StageProtocol>{});
  auto gate = rt.spawn<Gate>({});
  ASSERT_TRUE(rt.wait_idle(10s));
  std::promise<void> open;
  gate.send(Hold{open.get_future().share()});
  // Queued behind the gate, in this order: the pipeline's event, then work for another actor.
  first.send(Pass{});
  other.send(Pass{});
  open.set_value();
  ASSERT_TRUE(rt.wait_idle(10s));
  // Each stage a continuation at the back of the queue would have let "other" in after "first".
  EXPECT_EQ(*log, (std::vector<std::string>{"first", "second", "third", "other"}));
}

// Two actors that answer each other for ever (until told to stop) must not hold the pool's one
// thread from a third actor.
struct Volley {};
using VolleyProtocol = std::variant<Volley>;
struct Court {
  std::atomic<bool> stop{false};
  std::vector<Address<VolleyProtocol>> players;  // filled before the first volley
};
class Player : public Actor<VolleyProtocol> {
 public:
  Player(Court* court, std::size_t partner) : court_(court), partner_(partner) {}
  void on(Volley) {
    if (!court_->stop.load()) court_->players[partner_].send(Volley{});
  }

 private:
  Court* court_;
  std::size_t partner_;
};
struct Signal {
  std::shared_ptr<std::promise<void>> done;
};
using WitnessProtocol = std::variant<Signal>;
class Witness : public Actor<WitnessProtocol> {
 public:
  void on(const Signal& s) { s.done->set_value(); }
};

TEST(ThreadPoolRuntimeTest, TwoActorsThatKeepAnsweringEachOtherLeaveTheThreadToOthers) {
  Court court;
  ThreadPoolRuntime rt(1);
  court.players.push_back(rt.spawn<Player>({}, &court, std::size_t{1}));
  court.players.push_back(rt.spawn<Player>({}, &court, std::size_t{0}));
  auto witness = rt.spawn<Witness>({});
  ASSERT_TRUE(rt.wait_idle(10s));
  court.players[0].send(Volley{});
  auto done = std::make_shared<std::promise<void>>();
  auto seen = done->get_future();
  witness.send(Signal{done});
  // A bound on a failure, not a timing: a thread held by the volley would never get here.
  const bool handled = seen.wait_for(60s) == std::future_status::ready;
  court.stop.store(true);
  ASSERT_TRUE(rt.wait_idle(10s));
  EXPECT_TRUE(handled) << "the volley held the pool's thread from the third actor";
  EXPECT_GT(court.players[0].ref().metrics().handled, 1U);
}

// Many actors that pass messages on to each other, on four threads, fed from outside too: no
// actor's handler ever runs on two threads at once, and no message is lost.
struct Hop {
  int left = 0;
};
using HopProtocol = std::variant<Hop>;
struct HopShared {
  std::vector<Address<HopProtocol>> actors;
  std::atomic<int> overlaps{0};
  std::atomic<long> arrived{0};  // messages whose hops ran out
};
class Hopper : public Actor<HopProtocol> {
 public:
  Hopper(HopShared* shared, int index) : shared_(shared), index_(index) {}
  void on(Hop h) {
    if (inside_.exchange(true)) shared_->overlaps.fetch_add(1);
    ++handled_;  // a plain counter: TSan sees a race if two threads run this at once
    if (h.left == 0) {
      shared_->arrived.fetch_add(1);
    } else {
      // The next actor depends on the message only: the same hops in every run.
      const auto n = shared_->actors.size();
      const auto to = (static_cast<std::size_t>(index_) * 7 + static_cast<std::size_t>(h.left)) % n;
      shared_->actors[to].send(Hop{h.left - 1});
      if (h.left % 5 == 0) shared_->actors[(to + 1) % n].send(Hop{0});
    }
    inside_.store(false);
  }

 private:
  HopShared* shared_;
  int index_;
  std::atomic<bool> inside_{false};
  long handled_ = 0;
};

TEST(ThreadPoolRuntimeTest, NoActorRunsOnTwoThreadsAtOnceAndNoMessageIsLost) {
  HopShared shared;
  constexpr int kActors = 16;
  constexpr int kMessages = 2000;
  constexpr int kHops = 40;
  {
    ThreadPoolRuntime rt(4);
    for (int i = 0; i < kActors; ++i) shared.actors.push_back(rt.spawn<Hopper>({}, &shared, i));
    ASSERT_TRUE(rt.wait_idle(10s));
    std::vector<std::thread> feeders;
    for (int f = 0; f < 2; ++f) {
      feeders.emplace_back([&shared, f] {
        for (int m = f; m < kMessages; m += 2) {
          EXPECT_EQ(shared.actors[static_cast<std::size_t>(m % kActors)].send(Hop{kHops}),
                    SendStatus::kOk);
        }
      });
    }
    for (auto& t : feeders) t.join();
    ASSERT_TRUE(rt.wait_idle(60s));
  }
  EXPECT_EQ(shared.overlaps.load(), 0);
  // Each message arrives once, plus the extra ones sent at every hop whose count is a
  // multiple of 5 (40, 35, ..., 5: eight of them).
  EXPECT_EQ(shared.arrived.load(), static_cast<long>(kMessages) * (1 + kHops / 5));
}

TEST(ThreadPoolRuntimeTest, RequestToStoppedActorFailsFast) {
  ThreadPoolRuntime rt(2);
  auto counter = rt.spawn<Counter>({});
  auto client = rt.spawn<Client>({});
  counter.ref().stop();
  ASSERT_TRUE(rt.wait_idle(10s));
  // A long timeout: the test would hang for an hour if the error reply did not come at once.
  const auto r = ask(client, counter, Duration{1h});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kActorStopped);
}

// Keeps every promise it is given and never answers.
struct Hoard {
  using Reply = int;
};
using HoarderProtocol = std::variant<Hoard>;
class Hoarder : public Actor<HoarderProtocol> {
 public:
  void on(Hoard, Promise<int> p) { kept_.push_back(std::move(p)); }

 private:
  std::vector<Promise<int>> kept_;
};
struct AskHoarder {
  Address<HoarderProtocol> target;
  std::shared_ptr<std::promise<Reply<int>>> done;
};
using HoardClientProtocol = std::variant<AskHoarder>;
class HoardClient : public Actor<HoardClientProtocol> {
 public:
  void on(AskHoarder a) {
    request(a.target, Hoard{}, 10ms,
            [done = a.done](Reply<int> r) { done->set_value(std::move(r)); });
  }
};

TEST(ThreadPoolRuntimeTest, UnansweredRequestTimesOutOnTheRealClock) {
  ThreadPoolRuntime rt(2);
  auto hoarder = rt.spawn<Hoarder>({});
  auto client = rt.spawn<HoardClient>({});
  auto done = std::make_shared<std::promise<Reply<int>>>();
  auto future = done->get_future();
  client.send(AskHoarder{hoarder, done});
  const auto r = future.get();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kTimeout);
  EXPECT_EQ(client.ref().metrics().timeouts, 1U);
}

TEST(ThreadPoolRuntimeTest, HandlerExceptionRestartsTheActor) {
  ThreadPoolRuntime rt(2);
  auto counter = rt.spawn<Counter>({});
  auto client = rt.spawn<Client>({});
  counter.send(Increment{});
  counter.send(Explode{});
  counter.send(Increment{});
  const auto r = ask(client, counter);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, 1);
  EXPECT_EQ(counter.ref().metrics().restarts, 1U);
}

TEST(ThreadPoolRuntimeTest, ShutdownDrainsThenStopsEverything) {
  std::vector<ActorRef> refs;
  {
    ThreadPoolRuntime rt(2);
    for (int i = 0; i < 8; ++i) {
      auto c = rt.spawn<Counter>({});
      for (int k = 0; k < 1000; ++k) c.send(Increment{});
      refs.push_back(c.ref());
    }
    rt.shutdown({.drain = true});
    EXPECT_FALSE(rt.accepting());
  }
  // Cells outlive the runtime for whoever still holds a reference: safe to read and to send to.
  for (const auto& r : refs) {
    const auto m = r.metrics();
    EXPECT_TRUE(m.stopped);
    EXPECT_EQ(m.handled, 1000U);
  }
}

TEST(ThreadPoolRuntimeTest, SendAfterShutdownIsRefused) {
  Address<CounterProtocol> counter;
  {
    ThreadPoolRuntime rt(1);
    counter = rt.spawn<Counter>({});
    rt.shutdown();
  }
  EXPECT_EQ(counter.send(Increment{}), SendStatus::kStopped);
}

}  // namespace
}  // namespace mrs::actors::testing
