// One small protocol (a coordinator, three workers, a logger; requests, a timeout with a late
// reply, a handler that throws, an injected crash, restarts) run under 500 seeds: the outcome must
// not depend on the interleaving, and a seed must reproduce its trace.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "mrs/actors/deterministic_runtime.hpp"

namespace mrs::actors {
namespace {

using namespace std::chrono_literals;

struct Logged {
  int worker;
};
using LoggerProtocol = std::variant<Logged>;
class Logger : public Actor<LoggerProtocol> {
 public:
  explicit Logger(std::shared_ptr<std::map<int, int>> counts) : counts_(std::move(counts)) {}
  void on(Logged l) { ++(*counts_)[l.worker]; }

 private:
  std::shared_ptr<std::map<int, int>> counts_;
};

struct Work {
  using Reply = int;
  int item;
};
using WorkerProtocol = std::variant<Work>;

// Squares items. Throws on `poison`; answers `slow` after 2 s of virtual time.
class Worker : public Actor<WorkerProtocol> {
 public:
  Worker(int tag, int poison, int slow, Address<LoggerProtocol> logger)
      : tag_(tag), poison_(poison), slow_(slow), logger_(std::move(logger)) {}
  void on(Work w, Promise<int> p) {
    logger_.send(Logged{tag_});
    if (w.item == poison_) throw std::runtime_error("poisoned item");
    if (w.item == slow_) {
      after(2s, [p = std::move(p), v = w.item * w.item]() mutable { p.deliver(v); });
      return;
    }
    p.deliver(w.item * w.item);
  }

 private:
  int tag_;
  int poison_;
  int slow_;
  Address<LoggerProtocol> logger_;
};

struct Outcome {
  std::map<int, std::string> results;  // item -> value or error
  std::uint64_t late_replies = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t restarts = 0;
  std::map<int, int> logged;
  friend bool operator==(const Outcome&, const Outcome&) = default;
};

struct Begin {};
using CoordinatorProtocol = std::variant<Begin>;
class Coordinator : public Actor<CoordinatorProtocol> {
 public:
  Coordinator(std::vector<Address<WorkerProtocol>> workers,
              std::shared_ptr<std::map<int, std::string>> results)
      : workers_(std::move(workers)), results_(std::move(results)) {}
  void on(Begin) {
    for (int item = 0; item < 12; ++item) {
      const auto& w = workers_[static_cast<std::size_t>(item) % workers_.size()];
      request(w, Work{item}, 1s, [this, item](Reply<int> r) {
        (*results_)[item] = r ? std::to_string(*r) : std::string(to_string(r.error().code));
      });
    }
  }

 private:
  std::vector<Address<WorkerProtocol>> workers_;
  std::shared_ptr<std::map<int, std::string>> results_;
};

struct ProtocolRun {
  Outcome outcome;
  std::uint64_t digest;
};

ProtocolRun run_protocol(std::uint64_t seed) {
  DeterministicRuntime rt(seed);
  auto counts = std::make_shared<std::map<int, int>>();
  auto results = std::make_shared<std::map<int, std::string>>();
  auto logger = rt.spawn<Logger>({.name = "logger"}, counts);
  std::vector<Address<WorkerProtocol>> workers;
  workers.push_back(rt.spawn<Worker>({.name = "w0"}, 0, -1, -1, logger));
  workers.push_back(rt.spawn<Worker>({.name = "w1"}, 1, 4, -1, logger));  // item 4 throws
  workers.push_back(rt.spawn<Worker>({.name = "w2"}, 2, -1, 5, logger));  // item 5 is slow
  // w0 gets items 0, 3, 6, 9 in that order (FIFO from the coordinator): its 3rd crashes.
  rt.crash_actor(workers[0].id(), 3);
  auto coordinator = rt.spawn<Coordinator>({.name = "coordinator"}, workers, results);
  coordinator.send(Begin{});
  rt.advance(3s);
  ProtocolRun run;
  run.outcome.results = *results;
  run.outcome.logged = *counts;
  for (const auto& m : rt.metrics()) {
    run.outcome.late_replies += m.late_replies;
    run.outcome.timeouts += m.timeouts;
    run.outcome.restarts += m.restarts;
  }
  run.digest = rt.trace_digest();
  return run;
}

TEST(ProtocolSeedsTest, OutcomeIsTheSameUnder500SeedsAndEachSeedReplaysItsTrace) {
  const ProtocolRun reference = run_protocol(0);
  // The outcome itself, so that "the same for every seed" is about the right thing.
  ASSERT_EQ(reference.outcome.results.size(), 12U);
  EXPECT_EQ(reference.outcome.results.at(0), "0");
  EXPECT_EQ(reference.outcome.results.at(4), "handler failed");
  EXPECT_EQ(reference.outcome.results.at(5), "timeout");
  EXPECT_EQ(reference.outcome.results.at(6), "handler failed");  // injected crash of w0
  EXPECT_EQ(reference.outcome.results.at(11), "121");
  EXPECT_EQ(reference.outcome.late_replies, 1U);
  EXPECT_EQ(reference.outcome.timeouts, 1U);
  EXPECT_EQ(reference.outcome.restarts, 2U);
  EXPECT_EQ(reference.outcome.logged.at(1), 4);

  std::set<std::uint64_t> digests;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    const ProtocolRun run = run_protocol(seed);
    ASSERT_EQ(run.outcome, reference.outcome) << "seed " << seed;
    digests.insert(run.digest);
    if (seed % 50 == 0) {
      EXPECT_EQ(run_protocol(seed).digest, run.digest) << "seed " << seed;
    }
  }
  // The seeds really explored different interleavings.
  EXPECT_GT(digests.size(), 400U);
}

}  // namespace
}  // namespace mrs::actors
