#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace mrs::sim {

/// Inverse kinematics in closed form for six-revolute arms whose joints 2 and 3 are parallel
/// (not parallel to joint 1) and whose last three axes meet in one point (a spherical wrist):
/// the ortho-parallel arms with a spherical wrist of most industrial robots (KUKA, ABB, FANUC,
/// Staeubli, and the shipped arms), and also those whose joint 1 is not at a right angle to
/// joint 2.
///
/// The geometry is read off the chain at zero, as the product of exponentials: each joint's
/// axis direction and a point on it in the base frame, and the tool frame at zero. No
/// convention of the URDF's zero pose is assumed. The wrist centre then depends on joints 1-3
/// only: joint 1 from the wrist centre's offset along the parallel axes (two solutions), joint 3
/// from its distance to joint 2's axis (two), joint 2 from where it must go (one); the wrist
/// from the remaining rotation (two). Up to eight solutions, each exact.
///
/// Every solution is returned; which lie within the joint limits is the caller's to decide. A
/// branch where the solution set is a continuum (the wrist centre on joint 1's axis or on
/// joint 2's, joints 4 and 6 in line) is marked `singular`: there the returned solutions are
/// representatives (one value of the free angle), not all of them.
class ClosedFormIk {
 public:
  struct Axis {
    Eigen::Vector3d w;  ///< direction (unit), base frame, at zero
    Eigen::Vector3d p;  ///< a point on the axis, base frame, at zero
  };
  /// The chain's geometry, or nothing with `why` set when it does not fit the form.
  /// `axes` are the six joints base to tool; `tool_at_zero` is the tool frame with all joints 0.
  static std::optional<ClosedFormIk> fit(const std::vector<Axis>& axes,
                                         const Eigen::Isometry3d& tool_at_zero, std::string& why);

  struct Solutions {
    std::vector<Eigen::Matrix<double, 6, 1>> q;  ///< raw angles, each in (-pi, pi]
    bool singular = false;  ///< some branch had a continuum of solutions (representatives given)
    /// Some branch was a tangent solution of a pose a hair outside the workspace (rounding or
    /// quantization): only near the pose, so the caller checks it, and if it fails the check,
    /// "no solution" is no proof.
    bool clamped = false;
  };
  /// Every solution putting the tool at `target` (base frame). `free` gives the value a free
  /// angle takes at a singularity (the arm's current or preferred joints). `wrist_limits` are
  /// the lower and upper limits of joints 4 and 6: with axes 4 and 6 in line, the values of
  /// joint 4 at which one of the two is at a limit are tried too, so that the wrist's solutions
  /// within the limits are found there as well.
  [[nodiscard]] Solutions solve(const Eigen::Isometry3d& target,
                                const Eigen::Matrix<double, 6, 1>& free,
                                const std::array<double, 4>& wrist_limits) const;

  /// The wrist centre (where axes 4, 5 and 6 meet) at zero, base frame.
  [[nodiscard]] const Eigen::Vector3d& wrist_centre() const noexcept { return wrist_; }
  /// A description of the geometry for `mrs robots`-style output and tests.
  [[nodiscard]] std::string describe() const;

 private:
  /// The wrist's joints (4, 5, 6) for the rotation `rest` left after the arm's joints `arm`
  /// (1, 2, 3): each solution found is added to `out` with them.
  void solve_wrist(const Eigen::Matrix3d& rest, const std::array<double, 3>& arm,
                   const Eigen::Matrix<double, 6, 1>& free,
                   const std::array<double, 4>& wrist_limits, Solutions& out) const;
  std::array<Axis, 6> axes_;
  Eigen::Isometry3d tool_at_zero_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d wrist_ = Eigen::Vector3d::Zero();          ///< at zero, base frame
  Eigen::Vector3d wrist_in_tool_ = Eigen::Vector3d::Zero();  ///< the same in the tool frame
  double lateral_ = 0;  ///< the wrist centre's offset from axis 1 along axis 2 (constant)
};

}  // namespace mrs::sim
