#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/diagnostics.hpp"
#include "mrs/core/events.hpp"
#include "mrs/core/result.hpp"
#include "mrs/core/workcell_model.hpp"
#include "mrs/deduction/task_net.hpp"
#include "mrs/planner/pattern.hpp"
#include "mrs/sim/kinematics_cache.hpp"
#include "mrs/sim/robot_model.hpp"

namespace mrs::config {

/// One timed physical event of the operator's script.
struct ScriptEvent {
  double time_s = 0;
  std::string operator_id;
  core::PhysicalEvent::Kind kind = core::PhysicalEvent::Kind::kSelect;
  std::string object;
  /// drag: a location (its floor, plus `offset_m`) or an explicit `position` (the object's
  /// centre). The object rests on the location's floor: z is raised by half its height.
  std::string location;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> position;
  /// drag: the wireframe's heading about the cell's vertical axis afterwards (core::with_yaw);
  /// none: its orientation is kept.
  std::optional<double> yaw_rad;
  int line = 0;  ///< in the scenario file, for messages
};

/// An operator's command in the script (docs/scenario-format.md): at `time_s`, or at the moment
/// request `when_request` opens (then, unless it names another, it answers that request).
struct ScriptCommand {
  std::optional<double> time_s;
  std::uint64_t when_request = 0;
  core::OperatorCommand command;
  int line = 0;
};

/// Something that breaks during the run: robot `robot` becomes unavailable at `time_s`, or
/// once it has completed `after_steps` primitives (`kind` "unavailable"); or the next grasp of
/// `object` after `time_s` fails, the part slipping (`kind` "grasp_fails").
struct FaultEvent {
  double time_s = 0;
  std::string robot;
  std::string kind = "unavailable";  ///< unavailable, grasp_fails, moved_by_hand
  int after_steps = 0;
  std::string object;
  Eigen::Vector3d to = Eigen::Vector3d::Zero();  ///< moved_by_hand: where its box centre goes
  int line = 0;
};

/// A scenario file, loaded and checked whole (docs/scenario-format.md): the workcell, the robot
/// models, the task nets, the action patterns, the operator's script.
struct Scenario {
  std::string name;
  std::string description;
  std::string file;
  std::uint64_t seed = 1;
  double step_s = 0.001;
  core::WorkcellModel model;  ///< poses of the start; tool poses from `home`
  std::map<std::string, std::shared_ptr<const sim::RobotModel>> robot_models;
  std::map<std::string, Eigen::VectorXd> home;  ///< joint values at the start, per robot
  std::vector<deduction::TaskNet> task_nets;
  std::vector<std::string> task_net_files;
  std::shared_ptr<const planner::PatternSet> patterns;
  std::string patterns_dir;
  std::vector<ScriptEvent> script;      ///< in time order
  std::vector<ScriptCommand> commands;  ///< timed ones in time order, then the others
  std::vector<FaultEvent> faults;       ///< in time order

  /// Where drag `e` puts the wireframe (its box centre) of object `o` as it stands in the
  /// scenario (core::drag_destination).
  [[nodiscard]] Eigen::Vector3d drag_position(const ScriptEvent& e,
                                              const core::ObjectSpec& o) const;
};

/// Loads `path` and everything it names. Every problem is reported, as
/// `file:line:column: what is wrong`; nothing is returned half-loaded.
[[nodiscard]] core::Result<Scenario, core::Diagnostics> load_scenario(const std::string& path);
/// From text (tests); relative paths resolve against `dir`.
[[nodiscard]] core::Result<Scenario, core::Diagnostics> parse_scenario(const std::string& text,
                                                                       const std::string& file,
                                                                       const std::string& dir);

/// The scenario's task nets and action patterns, read again from their files (`reload`).
struct Rules {
  std::vector<deduction::TaskNet> task_nets;
  std::shared_ptr<const planner::PatternSet> patterns;
};
[[nodiscard]] core::Result<Rules, core::Diagnostics> reload_rules(const Scenario& s);

/// The robots' kinematics for the planner (IK against each URDF, cached), seeded by `seed` (the
/// run's `--seed`), else the scenario's seed. Only arms of the numerical solver use the seed.
[[nodiscard]] std::unique_ptr<sim::KinematicsCache> make_kinematics(
    const Scenario& s, std::optional<std::uint64_t> seed = std::nullopt);

/// The workcell after the script's drags up to `until_s` (wireframes where the operator put
/// them, solids where they were): what the planner sees when no robot has moved yet.
[[nodiscard]] std::shared_ptr<const core::WorkcellModel> model_after_drags(const Scenario& s,
                                                                           double until_s);

/// Two of the scenario's objects the script drags one right after the other (parts brought
/// together for a weld): `b`'s drag ends the pair, to `location` at `time_s`.
struct DraggedPair {
  std::string a, b;
  std::string location;
  double time_s = 0;
};
/// The script's drags of the scenario's own objects (not of composites it will weld), taken
/// two by two in script order.
[[nodiscard]] std::vector<DraggedPair> dragged_pairs(const Scenario& s);

/// The shipped case study (config/scenarios/weld_cell.yaml under `source_dir`).
[[nodiscard]] std::string shipped_scenario(const std::string& source_dir);

}  // namespace mrs::config
