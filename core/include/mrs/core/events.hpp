#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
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
  /// How the wireframe is turned in the cell, for drags and releases (with `position`, its
  /// box's pose).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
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

/// Where an object is in its task net, as deduction traces it: sent when deduction starts
/// tracing the object (in its net's initial state, a composite in the composite state) and each
/// time an event moves it.
struct ObjectTaskState {
  std::string object;
  std::string net;                ///< the task net's name
  std::string state;              ///< the net's state (its place) the object is in
  std::optional<double> time_s;   ///< the event's simulated time (none: a new object)
  std::vector<std::string> gone;  ///< objects no longer traced: the parts welded into `object`
};

/// What an operator tells a live session besides physical events: answers to its requests,
/// and commands (docs/operator-protocol.md). Checked by the session; a command it cannot take
/// gets an error reply with the reason and changes nothing. One struct per command, with what
/// that command says; `OperatorCommand` carries one of them.
namespace command {
/// Request: the cell was changed by hand; plan again from the state now.
struct Retry {};
/// Robot back (`available`) or taken out; with a request, also retry.
struct RobotAvailable {
  std::string robot;
  bool available = true;
};
/// Request: plan again, bypassing `constraint` (if its pattern allows).
struct Bypass {
  std::string constraint;
};
/// A request's task (or `task`) ends; its objects are free.
struct Cancel {
  std::uint64_t task = 0;  ///< 0: the task of the request answered
};
/// Approval request: execute the plan ranked `alternative` (1: the best).
struct Approve {
  int alternative = 1;
};
/// Approval request: cancel the task, or plan again with `replan`.
struct Reject {
  bool replan = false;
};
/// `task`: finish the primitives under way, start nothing new; afterwards `then`: ask, replan
/// or cancel.
struct Interrupt {
  std::uint64_t task = 0;
  std::string then = "ask";
};
/// Read task nets and patterns again; in force between plans.
struct Reload {};
/// This operator's plans wait for approval (`wait`) or execute at once.
struct Approval {
  bool wait = true;
};
}  // namespace command

/// The commands, in the order of `OperatorCommand::Kind` (checked below).
using CommandAction = std::variant<command::Retry, command::RobotAvailable, command::Bypass,
                                   command::Cancel, command::Approve, command::Reject,
                                   command::Interrupt, command::Reload, command::Approval>;

struct OperatorCommand {
  enum class Kind : std::uint8_t {
    kRetry,
    kRobotAvailable,
    kBypass,
    kCancel,
    kApprove,
    kReject,
    kInterrupt,
    kReload,
    kApproval,
  };
  std::string operator_id;
  std::string ref;            ///< the sender's id for this message, echoed in the reply
  std::uint64_t request = 0;  ///< the request answered (0: none)
  CommandAction action;

  [[nodiscard]] Kind kind() const noexcept { return static_cast<Kind>(action.index()); }
  /// The command of kind `k` with what it says left at its defaults.
  [[nodiscard]] static CommandAction action_of(Kind k);
};

template <OperatorCommand::Kind K, typename T>
inline constexpr bool kCommandIs =
    std::is_same_v<std::variant_alternative_t<static_cast<std::size_t>(K), CommandAction>, T>;
static_assert(kCommandIs<OperatorCommand::Kind::kRetry, command::Retry> &&
              kCommandIs<OperatorCommand::Kind::kRobotAvailable, command::RobotAvailable> &&
              kCommandIs<OperatorCommand::Kind::kBypass, command::Bypass> &&
              kCommandIs<OperatorCommand::Kind::kCancel, command::Cancel> &&
              kCommandIs<OperatorCommand::Kind::kApprove, command::Approve> &&
              kCommandIs<OperatorCommand::Kind::kReject, command::Reject> &&
              kCommandIs<OperatorCommand::Kind::kInterrupt, command::Interrupt> &&
              kCommandIs<OperatorCommand::Kind::kReload, command::Reload> &&
              kCommandIs<OperatorCommand::Kind::kApproval, command::Approval> &&
              std::variant_size_v<CommandAction> == 9);

[[nodiscard]] const char* to_string(OperatorCommand::Kind k) noexcept;
/// By protocol name ("retry", "robot_available", ...).
[[nodiscard]] std::optional<OperatorCommand::Kind> operator_command_kind(
    const std::string& name) noexcept;
/// Every protocol name, in the order of the enum.
[[nodiscard]] const std::vector<std::string>& operator_command_names();

}  // namespace mrs::core
