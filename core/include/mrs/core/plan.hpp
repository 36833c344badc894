#pragma once

/// The plan vocabulary every module speaks: the kinds of step a robot performs, the primitive
/// a step performs, and a plan's executable step. The planner emits plans of these steps
/// (planner::Plan carries them with what the search knows besides), the simulation executes
/// them unchanged (sim/schedule.hpp), and the DDS link puts the kind on the wire by its number
/// (`step_kind_at`).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mrs/core/strong_id.hpp"

namespace mrs::core {

/// What a step does (thesis: the primitive actions of a robot).
enum class StepKind : std::uint8_t { kMoveTo, kGrasp, kRelease, kHold, kWeld };
inline constexpr std::size_t kStepKinds = 5;

/// "move_to", "grasp", "release", "hold", "weld": the names in patterns, reports and the
/// operator protocol.
[[nodiscard]] const char* to_string(StepKind k) noexcept;
/// Every name, in the order of the enum.
[[nodiscard]] const std::vector<std::string>& step_kind_names();
/// By name; none for an unknown one.
[[nodiscard]] std::optional<StepKind> step_kind(std::string_view name) noexcept;
/// By number (the enum's order, as on the wire); none outside it.
[[nodiscard]] std::optional<StepKind> step_kind_at(std::uint64_t n) noexcept;

/// One primitive action of a robot (thesis: the output of the task planner).
struct Primitive {
  StepKind kind = StepKind::kMoveTo;
  ObjectId object;                                           ///< grasp/weld: the object
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();  ///< move_to: tool pose (world)
  ObjectId other;                                            ///< weld: the second object
  ObjectId composite;                                        ///< weld: the new object's id
  double duration_s = 0;                                     ///< hold: how long; weld: weld time
  /// move_to: the planner's joint values for `target` (the configuration its collision check
  /// used); empty, or not matching `target`, and the simulation solves the inverse kinematics.
  Eigen::VectorXd joints;
};

/// One step of a plan as it is executed: a robot's primitive and the steps it waits for.
struct PlanStep {
  StepId id;
  RobotId robot;
  Primitive primitive;
  std::vector<StepId> after;  ///< the steps it waits for
};

/// Step `id` of `robot`, doing `p` after the steps `after`: a plan written by hand (a script,
/// a benchmark, a test) names its steps and robots as text.
[[nodiscard]] inline PlanStep plan_step(std::string id, std::string robot, Primitive p,
                                        const std::vector<std::string>& after = {}) {
  PlanStep s{StepId{std::move(id)}, RobotId{std::move(robot)}, std::move(p), {}};
  for (const auto& a : after) s.after.emplace_back(a);
  return s;
}

}  // namespace mrs::core
