// Many actors and millions of messages on ThreadPoolRuntime(2): nothing is lost, and (in the TSan
// build) no data race.

#include <gtest/gtest.h>

#include <atomic>
#include <limits>
#include <thread>

#include "mrs/actors/thread_pool_runtime.hpp"

namespace mrs::actors {
namespace {

using namespace std::chrono_literals;

struct Hop {
  std::uint32_t ttl;
  std::uint64_t salt;
};
using HopperProtocol = std::variant<Hop>;

struct Totals {
  std::atomic<std::uint64_t> sent{0};
  std::atomic<std::uint64_t> received{0};
};

// Forwards each message to a pseudo-random peer until its ttl runs out.
class Hopper : public Actor<HopperProtocol> {
 public:
  Hopper(std::shared_ptr<std::vector<Address<HopperProtocol>>> peers, std::shared_ptr<Totals> t)
      : peers_(std::move(peers)), totals_(std::move(t)) {}
  void on(Hop h) {
    ++received_;
    totals_->received.fetch_add(1, std::memory_order_relaxed);
    if (h.ttl == 0) return;
    const std::uint64_t next = h.salt * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto& to = (*peers_)[static_cast<std::size_t>(next >> 33) % peers_->size()];
    totals_->sent.fetch_add(1, std::memory_order_relaxed);
    const auto status = to.send(Hop{h.ttl - 1, next});
    // Only during a shutdown may a peer have stopped.
    ASSERT_TRUE(status == SendStatus::kOk || status == SendStatus::kStopped);
  }

 private:
  std::shared_ptr<std::vector<Address<HopperProtocol>>> peers_;
  std::shared_ptr<Totals> totals_;
  std::uint64_t received_ = 0;
};

TEST(StressTest, ManyActorsMillionsOfMessagesNoneLost) {
  constexpr int kActors = 64;
  constexpr int kChains = 2000;
  constexpr std::uint32_t kTtl = 1000;  // 2000 chains x 1001 deliveries = 2,002,000 messages
  ThreadPoolRuntime rt(2);
  auto totals = std::make_shared<Totals>();
  auto peers = std::make_shared<std::vector<Address<HopperProtocol>>>();
  for (int i = 0; i < kActors; ++i) peers->push_back(rt.spawn<Hopper>({}, peers, totals));
  // Peers are all spawned before the first message, so the vector is not written concurrently.
  for (int c = 0; c < kChains; ++c) {
    totals->sent.fetch_add(1);
    ASSERT_EQ((*peers)[static_cast<std::size_t>(c % kActors)].send(
                  Hop{kTtl, static_cast<std::uint64_t>(c)}),
              SendStatus::kOk);
  }
  ASSERT_TRUE(rt.wait_idle(600s));
  EXPECT_EQ(totals->sent.load(), std::uint64_t{kChains} * (kTtl + 1));
  EXPECT_EQ(totals->received.load(), totals->sent.load());
  std::uint64_t handled = 0;
  for (const auto& m : rt.metrics()) handled += m.handled;
  EXPECT_EQ(handled, totals->sent.load());
  rt.shutdown();
}

TEST(StressTest, ShutdownWhileActorsAreBusyStopsEverythingWithoutDraining) {
  auto totals = std::make_shared<Totals>();
  auto peers = std::make_shared<std::vector<Address<HopperProtocol>>>();
  {
    ThreadPoolRuntime rt(2);
    for (int i = 0; i < 16; ++i) peers->push_back(rt.spawn<Hopper>({}, peers, totals));
    // Chains far too long to finish: shutdown must cut them off, not wait for them.
    for (int c = 0; c < 64; ++c) {
      (*peers)[static_cast<std::size_t>(c % 16)].send(
          Hop{std::numeric_limits<std::uint32_t>::max(), static_cast<std::uint64_t>(c)});
    }
    rt.shutdown({.drain = false});
  }
  std::uint64_t handled = 0;
  std::uint64_t dropped = 0;
  for (const auto& p : *peers) {
    const auto m = p.ref().metrics();
    EXPECT_TRUE(m.stopped);
    handled += m.handled;
    dropped += m.dropped_on_stop;
  }
  EXPECT_GT(handled, 0U);
  // A hop is either handled, dropped at stop, or refused because its receiver had stopped.
  EXPECT_LE(handled + dropped, totals->sent.load() + 64U);
}

struct Tick {};
using SinkProtocol = std::variant<Tick>;
class Sink : public Actor<SinkProtocol> {
 public:
  explicit Sink(std::shared_ptr<Totals> t) : totals_(std::move(t)) {}
  void on(Tick) { totals_->received.fetch_add(1, std::memory_order_relaxed); }

 private:
  std::shared_ptr<Totals> totals_;
};

TEST(StressTest, FanInFromManyThreadsIntoABoundedMailboxBalances) {
  constexpr int kThreads = 4;
  constexpr int kPerThread = 250'000;
  ThreadPoolRuntime rt(2);
  auto totals = std::make_shared<Totals>();
  auto sink = rt.spawn<Sink>(
      {.name = "sink", .mailbox = {.capacity = 1024, .overflow = OverflowPolicy::kReject}}, totals);
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> rejected{0};
  std::vector<std::thread> senders;
  for (int t = 0; t < kThreads; ++t) {
    senders.emplace_back([&] {
      for (int i = 0; i < kPerThread; ++i) {
        if (sink.send(Tick{}) == SendStatus::kOk) {
          accepted.fetch_add(1, std::memory_order_relaxed);
        } else {
          rejected.fetch_add(1, std::memory_order_relaxed);
        }
      }
    });
  }
  for (auto& s : senders) s.join();
  ASSERT_TRUE(rt.wait_idle(600s));
  const auto m = sink.ref().metrics();
  EXPECT_EQ(accepted.load() + rejected.load(), std::uint64_t{kThreads} * kPerThread);
  EXPECT_EQ(totals->received.load(), accepted.load());
  EXPECT_EQ(m.handled, accepted.load());
  EXPECT_EQ(m.rejected_full, rejected.load());
  EXPECT_LE(m.mailbox_high_water, 1024U);
  rt.shutdown();
}

}  // namespace
}  // namespace mrs::actors
