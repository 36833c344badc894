#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mrs::core {

class WorldQuery;

/// What the operator's device reports (thesis 3.2: physical events). `position` is where the
/// object's wireframe is, for drags and releases; the operator's script gives `time_s`.
struct PhysicalEvent {
  enum class Kind : std::uint8_t { kSelect, kDrag, kRelease };
  std::uint64_t seq = 0;  ///< Order of the event in the operator script (for reports).
  double time_s = 0;
  std::string operator_id;
  Kind kind = Kind::kSelect;
  std::string object;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Admitted by deduction's admission control (deduction::Admission): the pipeline gives its
  /// place back once the event is handled or rejected.
  bool admitted = false;
  /// The workcell as it was when the event happened (the session's snapshot): deduction asks
  /// its conditions of it, not of the world as it is by the time the event is interpreted, so
  /// an operator's next drag cannot change what an earlier release meant. None: the live world.
  std::shared_ptr<const WorldQuery> world;
};

[[nodiscard]] const char* to_string(PhysicalEvent::Kind k) noexcept;

/// A task the deduction component deduced, for the planner (thesis: task description).
struct TaskDescription {
  std::uint64_t seq = 0;  ///< 1, 2, 3... in the order tasks were deduced.
  std::string action;     ///< e.g. Move_Metal_Part, Weld_Metal_Part
  std::vector<std::string> objects;
  std::optional<Eigen::Vector3d> goal;  ///< Where the operator let go (Move), if any.
  double time_s = 0;
  std::string operator_id;
  std::uint64_t event_seq = 0;  ///< The physical event that completed it.
};

/// A physical event that could not be turned into a task step, and why. Reaches the report and
/// the log; never silently dropped.
struct RejectedEvent {
  std::uint64_t event_seq = 0;
  double time_s = 0;
  std::string operator_id;
  std::string event;
  std::string object;
  std::string reason;
};

/// A new object appeared in the workcell (at start, or a composite made by a weld).
struct ObjectCreated {
  std::string object;
  std::string kind;
  bool composite = false;
  std::vector<std::string> parts;  ///< For a composite: the objects it is made of.
};

/// What an operator tells a live session besides physical events: answers to its requests,
/// and commands (docs/operator-protocol.md). Checked by the session; a command it cannot take
/// gets an error reply with the reason and changes nothing.
struct OperatorCommand {
  enum class Kind : std::uint8_t {
    kRetry,           ///< request: the cell was changed by hand; plan again from the state now
    kRobotAvailable,  ///< robot back (true) or taken out (false); with a request, also retry
    kBypass,          ///< request: plan again, bypassing `constraint` (if its pattern allows)
    kCancel,          ///< request (or `task`): the task ends, its objects are free
    kApprove,         ///< approval request: execute the plan ranked `alternative` (1: best)
    kReject,          ///< approval request: cancel the task, or plan again with `replan`
    kInterrupt,       ///< `task`: finish the primitives under way, start nothing new
    kReload,          ///< read task nets and patterns again; in force between plans
    kApproval,        ///< this operator's plans wait for approval (`on`) or execute at once
  };
  Kind kind = Kind::kRetry;
  std::string operator_id;
  std::string ref;            ///< the sender's id for this message, echoed in the reply
  std::uint64_t request = 0;  ///< the request answered (0: none)
  std::uint64_t task = 0;     ///< cancel, interrupt: the task
  std::string robot;          ///< robot_available
  bool on = true;             ///< robot_available: available; approval: wait for approval
  std::string constraint;     ///< bypass
  int alternative = 1;        ///< approve: the rank of the plan, 1 = the best
  bool replan = false;        ///< reject: plan again instead of cancelling
  std::string then = "ask";   ///< interrupt: afterwards ask, replan or cancel
};

[[nodiscard]] const char* to_string(OperatorCommand::Kind k) noexcept;
/// By protocol name ("retry", "robot_available", ...).
[[nodiscard]] std::optional<OperatorCommand::Kind> operator_command_kind(
    const std::string& name) noexcept;
/// Every protocol name, in the order of the enum.
[[nodiscard]] const std::vector<std::string>& operator_command_names();

}  // namespace mrs::core
