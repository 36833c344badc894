#pragma once

#include <Eigen/Geometry>
#include <string>

namespace mrs::core {

/// What the planner asks about the robots' arms: whether a tool pose is reachable (inverse
/// kinematics against the robot's URDF, never a distance rule) and how long a motion takes in
/// joint space. The simulation implements it with a cache; tests may use fakes.
///
/// Implementations are safe to call from several threads at once and give the same answer
/// whatever the order of calls (a pose's answer depends on the pose alone).
class Kinematics {
 public:
  virtual ~Kinematics() = default;
  /// Whether robot `robot` can put its tool frame at `tool` (workcell frame).
  [[nodiscard]] virtual bool reachable(const std::string& robot,
                                       const Eigen::Isometry3d& tool) const = 0;
  /// Estimated time of a joint-space motion of robot `robot` between two tool poses, within
  /// its velocity limits; +infinity when either is unreachable.
  [[nodiscard]] virtual double travel_time_s(const std::string& robot,
                                             const Eigen::Isometry3d& from,
                                             const Eigen::Isometry3d& to) const = 0;
};

}  // namespace mrs::core
