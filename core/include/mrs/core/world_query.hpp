#pragma once

#include <Eigen/Core>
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
};

}  // namespace mrs::core
