#pragma once

// Tests that read as a message trace.
//
// `DeliveryLog` records a runtime's deliveries through its trace hook and names them
// "sender -> receiver: Type" by the actors' names ("test" for a message from outside any actor,
// " (system)" after replies, timers and supervision messages). `TraceFixture` is a deterministic
// runtime with a log, on which a test spawns actors, injects a message and reads what followed:
//
//   TraceFixture f;
//   auto sink = f.collect<core::TaskDescription>("sink");
//   auto p = spawn_deduction(f.rt, db, world, sink.address, sink.address);
//   f.inject(p.detector, event);
//   EXPECT_TRUE(f.expect("test -> user_action_detector: PhysicalEvent"));
//   EXPECT_TRUE(f.expect("user_action_detector -> messenger: Put"));
//   ...
//   EXPECT_TRUE(f.expect_quiet());
//
// Deliveries are compared in the order the runtime made them; the seed chooses that order where
// several messages are deliverable at once (`expect_unordered` takes such a group).

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/deterministic_runtime.hpp"
#include "support/collector.hpp"

namespace mrs::testing {

/// A message type's name without its namespaces ("mrs::core::PhysicalEvent" -> "PhysicalEvent").
inline std::string short_type(std::string_view type) {
  if (type.starts_with("sys:")) type.remove_prefix(4);
  const auto at = type.rfind("::");
  return std::string(at == std::string_view::npos ? type : type.substr(at + 2));
}

class DeliveryLog {
 public:
  /// `outside`: the name of a sender that is no actor (the test, a session's script loop).
  explicit DeliveryLog(std::string outside = "test") : outside_(std::move(outside)) {}

  /// The hook to give the runtime (`Runtime::set_trace_hook`, `RunOptions::on_delivery`); the
  /// log must outlive its use. Thread-safe.
  [[nodiscard]] actors::TraceHook hook() {
    return [this](const actors::TraceEvent& e) { add(e); };
  }
  void add(const actors::TraceEvent& e) {
    const std::lock_guard lock(mu_);
    raw_.push_back({e.sender.value(), e.receiver.value(), short_type(e.type), e.system});
  }

  /// Every delivery so far as "sender -> receiver: Type", named by `actors` (the runtime's
  /// metrics: `Runtime::metrics()` or `RunResult::metrics`).
  [[nodiscard]] std::vector<std::string> lines(
      const std::vector<actors::ActorMetrics>& actors) const {
    std::map<std::uint64_t, std::string> names;
    for (const auto& m : actors) names[m.id.value()] = m.name;
    const auto name = [&](std::uint64_t id) {
      const auto it = names.find(id);
      return it == names.end() ? outside_ : it->second;
    };
    const std::lock_guard lock(mu_);
    std::vector<std::string> out;
    out.reserve(raw_.size());
    for (const auto& r : raw_) {
      out.push_back(fmt::format("{} -> {}: {}{}", name(r.sender), name(r.receiver), r.type,
                                r.system ? " (system)" : ""));
    }
    return out;
  }
  [[nodiscard]] std::size_t size() const {
    const std::lock_guard lock(mu_);
    return raw_.size();
  }

 private:
  struct Raw {
    std::uint64_t sender, receiver;
    std::string type;
    bool system;
  };
  std::string outside_;
  mutable std::mutex mu_;
  std::vector<Raw> raw_;
};

class TraceFixture {
  // Before the runtime: its destructor still delivers (the actors' stops) to the hook.
  DeliveryLog log_;

 public:
  explicit TraceFixture(std::uint64_t seed = 1) : rt(seed) { rt.set_trace_hook(log_.hook()); }

  actors::DeterministicRuntime rt;

  /// Spawns actor `D` named `name`.
  template <typename D, typename... Args>
  actors::Address<typename D::Protocol> spawn(std::string name, Args&&... args) {
    return rt.spawn<D>({.name = std::move(name)}, std::forward<Args>(args)...);
  }
  /// Spawns a collector of `Ms...` named `name` (support/collector.hpp).
  template <typename... Ms>
  Collecting<Ms...> collect(std::string name) {
    return testing::collect<Ms...>(rt, std::move(name));
  }

  /// Sends `msg` to `to` from outside any actor ("test") and delivers until nothing is left.
  template <typename P, typename M>
  void inject(const actors::Address<P>& to, M&& msg) {
    (void)to.send(std::forward<M>(msg));
    rt.run_until_idle();
  }
  /// Moves virtual time by `by`, delivering what falls due on the way.
  void advance(actors::Duration by) { rt.advance(by); }
  /// Delivers what is deliverable now.
  void settle() { rt.run_until_idle(); }

  /// Takes every delivery made so far as expected (the setup before the part a test pins).
  void forget() { read_ = log_.size(); }
  /// Leaves out of the expectations the deliveries `skip` picks (say, time advances).
  template <typename F>
  void ignore(F&& skip) {
    skip_ = std::forward<F>(skip);
  }
  /// The deliveries made and not yet expected, without those ignored.
  [[nodiscard]] std::vector<std::string> unread() {
    const auto all = log_.lines(rt.metrics());
    std::vector<std::string> out;
    for (std::size_t i = read_; i < all.size(); ++i) {
      if (!skip_ || !skip_(all[i])) out.push_back(all[i]);
    }
    return out;
  }
  /// The next unread delivery is `line` ("sender -> receiver: Type").
  ::testing::AssertionResult expect(const std::string& line) { return expect_unordered({line}); }
  /// The next unread deliveries are `lines`, in any order (messages the seed may interleave).
  ::testing::AssertionResult expect_unordered(std::vector<std::string> lines) {
    const auto all = log_.lines(rt.metrics());
    std::vector<std::string> got;
    std::size_t i = read_;
    for (; i < all.size() && got.size() < lines.size(); ++i) {
      if (!skip_ || !skip_(all[i])) got.push_back(all[i]);
    }
    std::vector<std::string> want = lines;
    std::sort(want.begin(), want.end());
    std::vector<std::string> sorted = got;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != want) {
      return ::testing::AssertionFailure()
             << "expected " << fmt::format("{}", fmt::join(lines, " | ")) << "\n     got "
             << (got.empty() ? std::string("nothing") : fmt::format("{}", fmt::join(got, " | ")));
    }
    read_ = i;
    return ::testing::AssertionSuccess();
  }
  /// Nothing is deliverable and every delivery made was expected.
  ::testing::AssertionResult expect_quiet() {
    rt.run_until_idle();
    const auto rest = unread();
    if (rest.empty()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "unexpected deliveries: " << fmt::format("{}", fmt::join(rest, " | "));
  }

  [[nodiscard]] const DeliveryLog& log() const noexcept { return log_; }

 private:
  std::size_t read_ = 0;
  std::function<bool(const std::string&)> skip_;
};

}  // namespace mrs::testing
