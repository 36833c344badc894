#include "mrs/actors/thread_pool_runtime.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <future>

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
