#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "mrs/core/diagnostics.hpp"
#include "mrs/core/result.hpp"

namespace mrs::sim {

/// One moving joint of a robot's base-to-tool chain, with its limits from the URDF.
struct JointInfo {
  std::string name;
  bool prismatic = false;
  double lower = 0;  ///< rad or m; continuous joints get [-pi, pi]
  double upper = 0;
  double max_velocity = 0;  ///< rad/s or m/s; 0 when the URDF gives none
};

/// A serial robot arm loaded from URDF: the kinematic chain from its base link to its tool
/// frame, joint limits and velocity limits, forward and inverse kinematics (orocos-kdl).
///
/// The URDF is checked beyond what urdfdom checks: a link with two parents, a zero joint axis,
/// a lower limit above the upper one, a negative or zero mass on a moving link, a missing
/// base-to-tool chain. Missing mesh files are not an error (the simulation uses capsules).
/// Immutable after loading and safe to share between threads: solvers are made per call, and
/// each thread poses a copy of the KDL chain of its own (KDL's joints cache their last pose).
class RobotModel {
 public:
  struct IkOptions {
    int restarts = 30;  ///< Random restarts within the joint limits.
    double position_tolerance_m = 1e-4;
    double angle_tolerance_rad = 1e-3;
    /// false: the numerical solver even where the closed form applies (to check one by the
    /// other in tests).
    bool closed_form = true;
  };

  static core::Result<RobotModel, core::Diagnostics> load(const std::string& urdf_path,
                                                          const std::string& base = "base_link",
                                                          const std::string& tip = "tool0");
  static core::Result<RobotModel, core::Diagnostics> parse(const std::string& urdf_xml,
                                                           const std::string& file,
                                                           const std::string& base = "base_link",
                                                           const std::string& tip = "tool0");

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;
  ~RobotModel();

  /// Puts the tool centre point at `tcp` past the chain's tip link, as a robot controller's
  /// tool frame does (a vendor URDF ends at the flange): a fixed segment named `name` is
  /// appended, so forward(), inverse() and segment_frames() answer for the TCP from then on and
  /// the arm's last capsule is the tool itself. Before the model is shared.
  void mount_tool(const std::string& name, const Eigen::Isometry3d& tcp);

  [[nodiscard]] const std::string& name() const noexcept;
  [[nodiscard]] std::size_t dof() const noexcept;
  /// The URDF it was read from, as text (what a ROS 2 robot_description carries).
  [[nodiscard]] const std::string& urdf_xml() const noexcept;
  [[nodiscard]] const std::vector<JointInfo>& joints() const noexcept;

  /// The tool frame in the base frame for joint values `q` (dof() entries).
  [[nodiscard]] Eigen::Isometry3d forward(const Eigen::VectorXd& q) const;
  /// The frame at the end of every segment of the chain (base frame), base to tool: where the
  /// simulation puts the arm's collision capsules. The last one is the tool frame.
  [[nodiscard]] std::vector<Eigen::Isometry3d> segment_frames(const Eigen::VectorXd& q) const;
  /// The origin of every segment's end frame at `q`, seen from the frame in which the base
  /// stands at `base`, into `out` (resized to one per segment); returns the tool frame there,
  /// base * forward(q). What placing the capsules needs, each step of each moving arm: the
  /// frames' positions only, the chain walked once, nothing allocated once `out` has its size.
  Eigen::Isometry3d segment_origins(const Eigen::Isometry3d& base, const Eigen::VectorXd& q,
                                    std::vector<Eigen::Vector3d>& out) const;
  /// The links the segments end in (URDF link names), in the same order.
  [[nodiscard]] std::vector<std::string> segment_names() const;
  /// One segment of the chain as the URDF gives it: the frame it ends in is the previous one's
  /// times `origin` times the joint's motion (a rotation about `axis`, or a translation along
  /// it, by the joint's value; nothing for a fixed joint). What a viewer needs to pose the arm
  /// from joint values.
  struct Segment {
    enum class Joint { kFixed, kRevolute, kPrismatic };
    std::string link;
    Joint joint = Joint::kFixed;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< in the joint's frame
  };
  [[nodiscard]] std::vector<Segment> segments() const;
  /// What the URDF draws of the chain's links (their `<visual>`s), for a viewer; the simulation
  /// collides capsules, not these. `segment`: the link's frame is that segment's end frame, -1
  /// the base link's (the chain's root).
  struct Visual {
    enum class Shape { kBox, kCylinder, kSphere, kMesh };
    int segment = -1;
    std::string link;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< in the link's frame
    Shape shape = Shape::kBox;
    /// box: its sides; cylinder: radius and length (z: along its axis, the frame's z); sphere:
    /// radius (x).
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    std::string mesh;                                 ///< as the URDF gives it (a mesh)
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< a mesh's
    std::optional<Eigen::Vector4d> rgba;              ///< its material's colour, if given
  };
  [[nodiscard]] const std::vector<Visual>& visuals() const noexcept;
  /// Whether the tool can put its centre point at `point` (base frame) in some orientation.
  [[nodiscard]] bool can_reach_point(const Eigen::Vector3d& point, std::mt19937_64& rng,
                                     double tolerance_m = 1e-3) const;

  /// Which inverse kinematics the arm gets (docs/robots.md, "Inverse kinematics"): the closed
  /// form for six-revolute arms with parallel joints 2 and 3 and a spherical wrist whose
  /// geometry passed its check at load, else the numerical solver.
  enum class IkSolver { kClosedForm, kNumerical };
  [[nodiscard]] IkSolver ik_solver() const noexcept;
  /// Why the arm gets the numerical solver (empty for the closed form), or the closed form's
  /// geometry.
  [[nodiscard]] const std::string& ik_solver_note() const noexcept;

  /// An answer of the inverse kinematics. `kUnreachable` is a proof (the closed form found
  /// every configuration and none is within the limits, or the pose is outside the reach
  /// bounds); `kNotFound` is not: the numerical solver found none within its restarts.
  struct IkAnswer {
    enum class Status { kFound, kUnreachable, kNotFound };
    Status status = Status::kNotFound;
    std::optional<Eigen::VectorXd> q;  ///< when found: within the limits, nearest `preferred`
    std::string why;                   ///< when not found: the proof, or what was tried
  };
  /// Joint values within the limits that put the tool at `target` (base frame). Of several,
  /// the one nearest `preferred` (the least squared joint distance, then the least time at the
  /// joints' velocity limits) of those clear of the arm's own body (self_contact()), else the
  /// nearest. The numerical solver starts from `preferred`, then from
  /// `options.restarts` random configurations drawn with `rng`.
  [[nodiscard]] IkAnswer solve(const Eigen::Isometry3d& target, const Eigen::VectorXd& preferred,
                               std::mt19937_64& rng, const IkOptions& options) const;
  /// Whether the arm at `q` passes through itself: two of the simulation's link capsules
  /// (Workcell::arm_capsules) that are not neighbours along the chain overlap; their link names.
  /// Of several configurations for a pose, solve() takes the nearest one clear of this.
  [[nodiscard]] std::optional<std::string> self_contact(const Eigen::VectorXd& q) const;
  /// Every configuration within the limits that puts the tool at `target`, closed form only
  /// (each revolute joint's turns by 2 pi that stay within its limits count apart); empty for
  /// a numerical arm. For tests and the viewer.
  [[nodiscard]] std::vector<Eigen::VectorXd> all_solutions(const Eigen::Isometry3d& target) const;

  /// No configuration puts the tool's centre further than `outer_m` from the first joint's
  /// frame origin (which no joint moves), or nearer than `inner_m`: a proof of unreachable
  /// for any chain (the lengths between the frames do not change as revolute joints turn).
  struct ReachBounds {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< base frame
    double outer_m = 0;
    double inner_m = 0;
  };
  [[nodiscard]] const ReachBounds& reach_bounds() const noexcept;

  /// solve()'s configuration, or nothing.
  [[nodiscard]] std::optional<Eigen::VectorXd> inverse(const Eigen::Isometry3d& target,
                                                       const Eigen::VectorXd& seed,
                                                       std::mt19937_64& rng,
                                                       const IkOptions& options) const {
    return solve(target, seed, rng, options).q;
  }
  [[nodiscard]] std::optional<Eigen::VectorXd> inverse(const Eigen::Isometry3d& target,
                                                       const Eigen::VectorXd& seed,
                                                       std::mt19937_64& rng) const {
    return inverse(target, seed, rng, IkOptions{});
  }

  /// Uniformly random joint values within the limits.
  [[nodiscard]] Eigen::VectorXd random_configuration(std::mt19937_64& rng) const;

 private:
  // The steps of `solve`.
  /// The answer for a target outside the arm's reach bounds (a proof of unreachability).
  [[nodiscard]] std::optional<IkAnswer> outside_bounds(const Eigen::Isometry3d& target,
                                                       const IkOptions& options) const;
  /// `q` puts the tool on `target`, within the options' tolerances.
  [[nodiscard]] bool reproduces(const Eigen::VectorXd& q, const Eigen::Isometry3d& target,
                                const IkOptions& options) const;
  /// The closed form's answer, when it settles the question: found, or proved unreachable.
  /// None, and `proof_spoilt` set, when it cannot (a singular or tangent pose).
  [[nodiscard]] std::optional<IkAnswer> closed_form_answer(const Eigen::Isometry3d& target,
                                                           const Eigen::VectorXd& seed,
                                                           const IkOptions& options,
                                                           bool& proof_spoilt) const;
  /// The numerical solver's solution within the limits, from the seed and the restarts.
  [[nodiscard]] std::optional<Eigen::VectorXd> numerical_solution(const Eigen::Isometry3d& target,
                                                                  const Eigen::VectorXd& seed,
                                                                  std::mt19937_64& rng,
                                                                  const IkOptions& options) const;

  struct Impl;
  explicit RobotModel(std::unique_ptr<Impl> impl);
  void fit_solver();  ///< after the chain changes: the closed form's geometry, or why not
  std::unique_ptr<Impl> impl_;
};

/// `xml` with `prefix` before the name of every joint (a <joint>'s name, a <mimic>'s joint, a
/// transmission's <joint>): the URDF whose joints are those of a joint state published with
/// that prefix. Links keep their names. `xml` itself if the prefix is empty or it is not XML.
[[nodiscard]] std::string urdf_with_joint_prefix(const std::string& xml, const std::string& prefix);

}  // namespace mrs::sim
