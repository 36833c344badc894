#pragma once

/// Why simulated time stands still: the one mechanism that pauses it.
///
/// Simulated time is the `Workcell`'s clock and only the `SimulationActor` advances it. It runs
/// while the gate below is open and the horizon (`RunUntil`, set by the session's driver) is
/// ahead. Every reason to stand still is a count in this gate, changed by one message
/// (`sim::Gate`) or by the simulation itself:
///
/// | reason             | taken (+1)                                    | given back (-1) |
/// |--------------------|-----------------------------------------------|-----------------------------------------------------------|
/// | `kPlanning`        | the session, before it asks for a description to plan a task | the
/// executive, with the first steps of that plan; or the session, when the plan is not executed | |
/// `kStepsAnnounced`  | the executive, +n for n steps it releases     | each coordinated `Perform`
/// that arrives                   | | `kOutcomeUnread`   | the simulation, for each coordinated
/// outcome it delivers | the executive, when it has acted on that outcome | | `kReportUnread`    |
/// the executive, with the last outcome of a plan (or an empty plan) | the session, when it has
/// acted on the plan's report |
///
/// So the world stands still while a plan is made, steps released together start at the same
/// simulated time, a step released by a completion starts at that completion's time, and the
/// session decides what follows a plan (a repair, the next task, an operator request) before
/// time goes on. Counts are changed by different senders whose messages may arrive in either
/// order, so a count may go below zero for a while (a `Perform` before its announcement); the
/// gate is open when no count is above zero and the two step counts are exactly zero.
/// docs/architecture.md section 3.2 walks through a plan.

#include <array>
#include <string>

namespace mrs::sim {

enum class Pause { kPlanning, kStepsAnnounced, kOutcomeUnread, kReportUnread };
inline constexpr std::size_t kPauseReasons = 4;

[[nodiscard]] const char* to_string(Pause p) noexcept;

class TimeGate {
 public:
  void add(Pause why, int n) noexcept { counts_[static_cast<std::size_t>(why)] += n; }
  [[nodiscard]] int count(Pause why) const noexcept {
    return counts_[static_cast<std::size_t>(why)];
  }
  [[nodiscard]] bool open() const noexcept {
    return count(Pause::kStepsAnnounced) == 0 && count(Pause::kOutcomeUnread) == 0 &&
           count(Pause::kPlanning) <= 0 && count(Pause::kReportUnread) <= 0;
  }
  /// "planning 1, outcomes unread 2", or "open".
  [[nodiscard]] std::string why() const;

 private:
  std::array<int, kPauseReasons> counts_{};
};

/// A change of the gate's counts, sent to the simulation as one message (so that an
/// acknowledgement and the announcement of the steps it releases arrive together).
struct Gate {
  std::array<int, kPauseReasons> delta{};
  [[nodiscard]] static Gate of(Pause why, int n) { return Gate{}.plus(why, n); }
  [[nodiscard]] Gate plus(Pause why, int n) const {
    Gate g = *this;
    g.delta[static_cast<std::size_t>(why)] += n;
    return g;
  }
};

}  // namespace mrs::sim
