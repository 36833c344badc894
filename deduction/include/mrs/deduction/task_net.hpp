#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "mrs/core/diagnostics.hpp"
#include "mrs/core/result.hpp"
#include "mrs/deduction/pt_net.hpp"
#include "mrs/deduction/reachability.hpp"

namespace mrs::deduction {

/// The logical events of the operator's device, as the UserActionDetector emits them.
enum class LogicalEvent : std::uint8_t { kGrasp, kRelease };

[[nodiscard]] const char* to_string(LogicalEvent e) noexcept;

/// A named condition of a task net. Events (`Grasp`, `Release`) come from the logical event;
/// position conditions are evaluated by asking the world. Conditions in one `exclusive_group`
/// never hold together; within a group, earlier declarations have priority, and a `fallback`
/// condition holds exactly when no other condition of its group does.
struct ConditionDecl {
  enum class Kind : std::uint8_t { kEvent, kPosition };
  std::string name;
  Kind kind = Kind::kPosition;
  std::string exclusive_group;
  bool fallback = false;
  friend bool operator==(const ConditionDecl&, const ConditionDecl&) = default;
};

/// One row of the thesis's task net: from `start`, when the transition condition holds, emit
/// `action` (empty: no action) and go to `end`. The transition condition is a logical event, a
/// position condition, or both (`event` and `guard`; at least one is set). A quadruple without an
/// event fires on its own as soon as its start state is reached and its guard holds.
struct Quadruple {
  std::string start;
  std::string event;  ///< "Grasp", "Release" or empty.
  std::string guard;  ///< A position condition, or empty.
  std::string action;
  std::string end;
  friend auto operator<=>(const Quadruple&, const Quadruple&) = default;
};

/// A task net: an order-independent set of quadruples over named states and conditions. It is
/// identified by the actions it can generate; two nets with the same quadruples in a different
/// order are equal.
class TaskNet {
 public:
  std::string name;
  std::vector<std::string> object_kinds;  ///< The kinds of object that use this net.
  std::string initial_state;
  /// Where a composite made by a weld starts (thesis 5.4: Welding Position); empty: initial.
  std::string composite_initial_state;
  std::vector<ConditionDecl> conditions;  ///< In priority order within each exclusive group.
  std::vector<Quadruple> quadruples;

  /// The actions this net can generate, sorted.
  [[nodiscard]] std::set<std::string> actions() const;
  /// Every state named by a quadruple or as initial, sorted.
  [[nodiscard]] std::vector<std::string> states() const;
  [[nodiscard]] const ConditionDecl* condition(const std::string& n) const;

  /// One place per state (the initial state holds the token), one transition per quadruple;
  /// the event, guard and action travel in `<toolspecific tool="TaskDeduction">`.
  [[nodiscard]] PtNet compile() const;
  /// Reads a task net back from a P/T net whose transitions carry TaskDeduction tool data.
  /// Fails (with the reasons) when the net is not one.
  [[nodiscard]] static core::Result<TaskNet, core::Diagnostics> from_pt_net(const PtNet& net);

  /// Structural problems: unknown conditions, quadruples with no condition, a missing initial
  /// state. Loaders call this and report every problem.
  void validate(const std::string& file, core::Diagnostics& diags) const;

  friend bool operator==(const TaskNet& a, const TaskNet& b);
};

/// What `mrs nets check` adds for a task net.
struct TaskNetReport {
  std::string name;
  std::vector<std::string> actions;
  /// Pairs of quadruples leaving the same state whose conditions are not declared exclusive.
  struct Conflict {
    Quadruple a;
    Quadruple b;
  };
  std::vector<Conflict> nondeterminism;
  std::vector<std::string> unreachable_states;  ///< Never marked from the initial state.
};

/// `compiled` is the P/T net the reachability report is about (from `compile()` or from PNML).
[[nodiscard]] TaskNetReport analyse_task_net(const TaskNet& net, const PtNet& compiled,
                                             const ReachabilityReport& r);
[[nodiscard]] nlohmann::json task_net_json(const TaskNetReport& r);
[[nodiscard]] std::string task_net_text(const TaskNetReport& r);

/// Answers position conditions for one event. Each condition is asked at most once per event.
class ConditionEvaluator {
 public:
  virtual ~ConditionEvaluator() = default;
  [[nodiscard]] virtual bool holds(const std::string& condition) = 0;
};

/// A task net compiled for tracing: states, conditions and actions as small integers, and per
/// state the quadruples leaving it, in priority order. Immutable; share it between interpreters.
class CompiledTaskNet {
 public:
  using StateId = std::uint16_t;
  static constexpr std::size_t kMaxActionsPerEvent = 4;

  /// Fails if the net does not validate.
  static core::Result<std::shared_ptr<const CompiledTaskNet>, core::Diagnostics> build(TaskNet net);

  [[nodiscard]] const TaskNet& net() const noexcept { return net_; }
  [[nodiscard]] StateId initial_state() const noexcept { return initial_; }
  [[nodiscard]] std::optional<StateId> state(const std::string& name) const;
  [[nodiscard]] const std::string& state_name(StateId s) const { return states_[s]; }

  /// The outcome of one logical event on one object.
  struct Trace {
    bool accepted = false;  ///< False: no quadruple takes this event in this state.
    StateId state = 0;      ///< The state after the event (unchanged when not accepted).
    std::uint8_t action_count = 0;
    std::array<std::uint16_t, kMaxActionsPerEvent> actions{};  ///< Indexes into `quadruples`.
    std::uint8_t steps = 0;                                    ///< Quadruples fired.
  };

  /// Fires the quadruple that takes `event` in `state`, then every guarded quadruple without an
  /// event that follows, as the thesis's net does after a Release.
  [[nodiscard]] Trace on_event(StateId state, LogicalEvent event, ConditionEvaluator& eval) const;

  [[nodiscard]] const std::string& action_of(std::uint16_t quadruple) const {
    return net_.quadruples[quadruple].action;
  }

 private:
  struct Edge {
    std::uint16_t quadruple;
    StateId end;
    std::int16_t guard;  // condition index, -1 for none
    std::int8_t event;   // LogicalEvent, -1 for none
    bool has_action;
  };
  // Chooses among `edges` (same start, same event) the one whose guard holds, by priority.
  const Edge* choose(const std::vector<Edge>& edges, ConditionEvaluator& eval, std::uint64_t& asked,
                     std::uint64_t& held) const;

  TaskNet net_;
  std::vector<std::string> states_;
  StateId initial_ = 0;
  std::vector<std::vector<Edge>> on_grasp_, on_release_, automatic_;  // per state
  std::vector<const ConditionDecl*> condition_decl_;                  // by condition index
};

}  // namespace mrs::deduction
