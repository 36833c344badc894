#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>

namespace mrs::core {

/// Where two arms' links would come too close (kinematics.hpp, Kinematics::arms_meet).
struct ArmContact {
  std::string link;        ///< of the first robot (a URDF link name)
  std::string other_link;  ///< of the second
  double gap_m = 0;        ///< between the links' surfaces at the closest (negative: they overlap)
};

/// One robot's arm along a joint-space motion, as a Kinematics implementation samples it: made
/// once per motion (Kinematics::arm_sweep), then compared with others cheaply.
class ArmSweep {
 public:
  virtual ~ArmSweep() = default;
};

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
  /// The same with how sure the answer is: `kUnreachable` is a proof (no configuration within
  /// the limits reaches the pose), `kNotFound` is not (a numerical solver found none within its
  /// budget). A plan that no candidate passes is a proof only if no check failed on
  /// `kNotFound` (docs/patterns.md, "When no plan is a proof"). By default `reachable()` is
  /// taken at its word (a test's fake is its own model).
  enum class Reach { kReached, kUnreachable, kNotFound };
  [[nodiscard]] virtual Reach reach(const std::string& robot, const Eigen::Isometry3d& tool) const {
    return reachable(robot, tool) ? Reach::kReached : Reach::kUnreachable;
  }
  /// Why `tool` is not reached: the proof (which joint limits rule out the configurations that
  /// reach it, or the reach bound it is outside), or what the solver tried. Empty if unknown.
  [[nodiscard]] virtual std::string why_not(const std::string& /*robot*/,
                                            const Eigen::Isometry3d& /*tool*/) const {
    return {};
  }
  /// Estimated time of a joint-space motion of robot `robot` between two tool poses, within
  /// its velocity limits; +infinity when either is unreachable.
  [[nodiscard]] virtual double travel_time_s(const std::string& robot,
                                             const Eigen::Isometry3d& from,
                                             const Eigen::Isometry3d& to) const = 0;
  /// The joint values the planner means by tool pose `tool` (what the robot is sent, and what
  /// the arms are checked in); nothing when unreachable or not known.
  [[nodiscard]] virtual std::optional<Eigen::VectorXd> joints(
      const std::string& /*robot*/, const Eigen::Isometry3d& /*tool*/) const {
    return std::nullopt;
  }
  /// Whether the arms of `a` and `b` can reach a common point at all (a cheap test first).
  [[nodiscard]] virtual bool arms_may_meet(const std::string& /*a*/,
                                           const std::string& /*b*/) const {
    return false;
  }
  /// Whether the links of robot `a`, moving straight in joint space from the configuration of
  /// `a_from` to that of `a_to` (the same pose: standing), can come within the clearance of the
  /// links of `b` doing the same: every configuration of the one against every configuration of
  /// the other, as no timing between two motions that overlap is assumed. The closest contact
  /// when they can. Tools are left out: they may touch what they work on, as in the simulation.
  [[nodiscard]] virtual std::optional<ArmContact> arms_meet(
      const std::string& /*a*/, const Eigen::Isometry3d& /*a_from*/,
      const Eigen::Isometry3d& /*a_to*/, const std::string& /*b*/,
      const Eigen::Isometry3d& /*b_from*/, const Eigen::Isometry3d& /*b_to*/) const {
    return std::nullopt;
  }
  /// The same in two steps: each motion sampled once (null when a pose is unreachable or the
  /// arms are not modelled), then any two compared. The planner checks many pairs per plan.
  [[nodiscard]] virtual std::shared_ptr<const ArmSweep> arm_sweep(
      const std::string& /*robot*/, const Eigen::Isometry3d& /*from*/,
      const Eigen::Isometry3d& /*to*/) const {
    return nullptr;
  }
  [[nodiscard]] virtual std::optional<ArmContact> arms_meet(const ArmSweep& /*a*/,
                                                            const ArmSweep& /*b*/) const {
    return std::nullopt;
  }
};

}  // namespace mrs::core
