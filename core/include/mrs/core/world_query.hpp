#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace mrs::core {

/// What the components ask about the workcell, without knowing how it is simulated
/// (the thesis's "communicate with MRS only through well defined interfaces"). The simulation
/// implements it; tests use small fakes.
///
/// Implementations must be safe to call from any actor's strand: they answer from an immutable
/// snapshot or forward to the world's own strand, never touch the physics from two threads.
/// Positions are in the workcell frame, in metres.
class WorldQuery {
 public:
  virtual ~WorldQuery() = default;

  /// Whether `point` lies inside the workspace of at least one robot.
  [[nodiscard]] virtual bool inside_any_workspace(const Eigen::Vector3d& point) const = 0;
  /// The welding location that contains `point`, if any.
  [[nodiscard]] virtual std::optional<std::string> welding_location_at(
      const Eigen::Vector3d& point) const = 0;
  /// The objects whose wireframe (the operator's intent) is at location `name`.
  [[nodiscard]] virtual std::vector<std::string> wireframes_at(const std::string& name) const = 0;

  /// The objects whose solid body occupies location `name` (what blocks it), sorted.
  [[nodiscard]] virtual std::vector<std::string> objects_at(const std::string& name) const = 0;
  /// Whether `point` is in robot `robot`'s workspace: its tool can reach it in some orientation.
  [[nodiscard]] virtual bool inside_workspace(const std::string& robot,
                                              const Eigen::Vector3d& point) const = 0;
  /// Whether robot `robot` can put its tool frame at `pose` (inverse kinematics, its URDF).
  [[nodiscard]] virtual bool can_reach(const std::string& robot,
                                       const Eigen::Isometry3d& pose) const = 0;
  [[nodiscard]] virtual std::optional<Eigen::Isometry3d> object_pose(
      const std::string& id) const = 0;
  [[nodiscard]] virtual std::optional<Eigen::Isometry3d> tool_pose(
      const std::string& robot) const = 0;
  /// What robot `robot` holds, if anything.
  [[nodiscard]] virtual std::optional<std::string> held_by(const std::string& robot) const = 0;
  /// Where object `id`'s wireframe is (a world that does not know: none).
  [[nodiscard]] virtual std::optional<Eigen::Isometry3d> wireframe_pose(
      const std::string& /*id*/) const {
    return std::nullopt;
  }
  /// How far apart the nearest welding spots of `a` and `b` are with both at their
  /// wireframes, metres (none: either has no welding spot, the wireframes stand in each other's
  /// place, or the world does not know).
  [[nodiscard]] virtual std::optional<double> welding_gap(const std::string& /*a*/,
                                                          const std::string& /*b*/) const {
    return std::nullopt;
  }
};

/// A world with nothing in it: every query answers "no" or "none". Test doubles derive from it
/// and answer the questions their test is about.
class EmptyWorld : public WorldQuery {
 public:
  bool inside_any_workspace(const Eigen::Vector3d&) const override { return false; }
  std::optional<std::string> welding_location_at(const Eigen::Vector3d&) const override {
    return std::nullopt;
  }
  std::vector<std::string> wireframes_at(const std::string&) const override { return {}; }
  std::vector<std::string> objects_at(const std::string&) const override { return {}; }
  bool inside_workspace(const std::string&, const Eigen::Vector3d&) const override { return false; }
  bool can_reach(const std::string&, const Eigen::Isometry3d&) const override { return false; }
  std::optional<Eigen::Isometry3d> object_pose(const std::string&) const override {
    return std::nullopt;
  }
  std::optional<Eigen::Isometry3d> tool_pose(const std::string&) const override {
    return std::nullopt;
  }
  std::optional<std::string> held_by(const std::string&) const override { return std::nullopt; }
};

/// A world without bounds and without welding locations: every release is inside some robot's
/// workspace and welds nothing, so the task nets deduce moves. Deduction's load tests and its
/// benchmark drive the pipeline with it.
class OpenWorld final : public EmptyWorld {
 public:
  bool inside_any_workspace(const Eigen::Vector3d&) const override { return true; }
};

}  // namespace mrs::core
