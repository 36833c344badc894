#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mrs::core {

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

}  // namespace mrs::core
