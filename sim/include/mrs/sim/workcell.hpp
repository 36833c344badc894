#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/result.hpp"
#include "mrs/sim/robot_model.hpp"

namespace mrs::sim {

/// The physical workcell in ODE: objects as rigid boxes with mass on a floor (z = 0), robots
/// as kinematic arms driven from forward kinematics (a capsule along each link of the chain,
/// 5 cm radius, 3 cm for the tool), grasp/release/weld. Capsules within two of each other on
/// the same arm never collide (they meet at joints; a wrist's segments of no length have no
/// capsule and put no distance between them); nor do an arm's first two capsules and the floor.
///
/// Every object has a *solid* pose (the physics) and a *wireframe* pose (the operator's intent,
/// which never collides). Not thread-safe, like ODE itself: one actor (one strand) owns a
/// Workcell and every call to it. Deterministic: the same calls with the same seed give the same
/// poses bit for bit (fixed step `dWorldStep`, `dRandSetSeed` at construction).
///
/// Units: metres, kilograms, seconds; poses in the workcell frame (z up).
class Workcell {
 public:
  explicit Workcell(std::uint64_t seed);
  Workcell(const Workcell&) = delete;
  Workcell& operator=(const Workcell&) = delete;
  ~Workcell();

  // ---- Objects
  /// Where a gripper may take an object, in the object's frame (x: approach direction).
  struct GripPoint {
    std::string name;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  };
  /// What an object is, beyond its pose: a box of `size_m`, its mass, its grip points and the
  /// spots where it may be welded (both in the object's frame).
  struct ObjectSpec {
    std::string kind;
    Eigen::Vector3d size_m = Eigen::Vector3d::Constant(0.1);
    double mass_kg = 1.0;
    std::vector<GripPoint> grip_points;
    std::vector<Eigen::Vector3d> welding_spots;
    /// A composite the simulation welded: how far apart the parts' nearest welding spots were
    /// at the weld (its record of the weld).
    std::optional<double> weld_gap_m;
  };
  core::Status add_object(const std::string& id, const ObjectSpec& spec,
                          const Eigen::Isometry3d& pose);
  core::Status add_object(const std::string& id, const Eigen::Vector3d& size_m, double mass_kg,
                          const Eigen::Isometry3d& pose);
  /// The object's spec; a composite has its parts' grip points and welding spots, in its frame.
  [[nodiscard]] const ObjectSpec& spec(const std::string& id) const;
  /// Grip points in the workcell frame, at the object's current solid pose.
  [[nodiscard]] std::vector<GripPoint> grip_points_world(const std::string& id) const;
  [[nodiscard]] bool has_object(const std::string& id) const;
  [[nodiscard]] std::vector<std::string> objects() const;
  [[nodiscard]] Eigen::Isometry3d solid_pose(const std::string& id) const;
  [[nodiscard]] Eigen::Isometry3d wireframe_pose(const std::string& id) const;
  void set_wireframe_pose(const std::string& id, const Eigen::Isometry3d& pose);
  /// Objects whose solid geometry overlaps the box `size_m` centred at `center`.
  [[nodiscard]] std::vector<std::string> objects_in(const Eigen::Isometry3d& center,
                                                    const Eigen::Vector3d& size_m) const;
  /// Moves an object by hand (teleport), e.g. an operator moving it during execution.
  void place(const std::string& id, const Eigen::Isometry3d& pose);
  /// The box around an object's geometry in its own frame: its centre and size (a part: its
  /// box; a composite: the box around its parts).
  struct Box {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  };
  [[nodiscard]] Box bounding_box(const std::string& id) const;

  // ---- Locations (welding, pallet, parking...): named boxes in the workcell
  struct Location {
    std::string name;
    std::string kind;  ///< "welding", "pallet", "parking", or another name the scenario uses
    Eigen::Isometry3d center = Eigen::Isometry3d::Identity();
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
    /// Whether `point` lies inside the location's box.
    [[nodiscard]] bool contains(const Eigen::Vector3d& point) const;
  };
  core::Status add_location(Location location);
  [[nodiscard]] const std::vector<Location>& locations() const noexcept;
  /// `objects_in` of each of `locations()`, in that order, in one pass over the objects.
  [[nodiscard]] std::vector<std::vector<std::string>> objects_in_locations() const;

  // ---- Robots
  core::Status add_robot(const std::string& id, std::shared_ptr<const RobotModel> model,
                         const Eigen::Isometry3d& base);
  /// The capsules along an arm: one along every segment of the chain at least 2 cm long, from
  /// the origin of the frame before it to the origin of its own (segment_frames), 5 cm in
  /// radius, 3 cm for the tool's segment (the last).
  struct ArmCapsule {
    std::size_t segment = 0;
    double radius_m = 0;
    double length_m = 0;
  };
  [[nodiscard]] static std::vector<ArmCapsule> arm_capsules(const RobotModel& model);
  void set_joints(const std::string& robot, const Eigen::VectorXd& q);
  [[nodiscard]] const Eigen::VectorXd& joints(const std::string& robot) const;
  [[nodiscard]] Eigen::Isometry3d tool_pose(const std::string& robot) const;
  [[nodiscard]] const RobotModel& model(const std::string& robot) const;
  [[nodiscard]] std::shared_ptr<const RobotModel> shared_model(const std::string& robot) const;
  [[nodiscard]] const Eigen::Isometry3d& base(const std::string& robot) const;
  [[nodiscard]] std::vector<std::string> robots() const;

  /// Attaches `object` to the robot's tool at their relative pose of this moment; it then
  /// follows the tool. Fails if the robot holds something or the object is held.
  /// Holds `object` at its pose relative to the tool now. Fails unless the tool point is within
  /// kGraspReach of the object's box.
  core::Status grasp(const std::string& robot, const std::string& object);
  static constexpr double kGraspReach = 0.03;  ///< m
  /// Lets go of what the robot holds; the object is a free rigid body again.
  core::Status release(const std::string& robot);
  [[nodiscard]] std::optional<std::string> held_by(const std::string& robot) const;
  /// Fuses `a` and `b` into one rigid body `composite` (their relative pose kept); the parts
  /// cease to exist. A robot holding a part holds the composite. Fails unless both have welding
  /// spots and the nearest two of them, where the parts are, lie within kWeldContactM.
  core::Status weld(const std::string& a, const std::string& b, const std::string& composite);
  static constexpr double kWeldContactM = 0.01;
  /// The parts a composite was welded from (empty for a plain object).
  [[nodiscard]] std::vector<std::string> parts_of(const std::string& composite) const;
  /// Where a composite's parts stand now, in the order of `parts_of`: each part's object frame
  /// (the centre of its box) as it was welded, carried with the composite's body.
  [[nodiscard]] std::vector<Eigen::Isometry3d> part_poses(const std::string& composite) const;

  /// A robot link (not its tool) touching an object or another robot, seen in the last step.
  struct Collision {
    std::string robot;
    std::string link;
    std::string other;  ///< an object id, or "robot_x/link_y"
  };
  /// Advances the physics by one fixed step.
  void step(double dt_s);
  /// What the arms touched during the last step (arms are kinematic: they push nothing, and a
  /// touch is reported, not simulated). The tool may touch what it works on.
  [[nodiscard]] const std::vector<Collision>& collisions() const noexcept;
  [[nodiscard]] double time_s() const noexcept { return time_s_; }
  /// Whether no free object moves (every body below 1 mm/s and 0.01 rad/s).
  [[nodiscard]] bool at_rest() const;
  /// Moves the clock to `t_s` without stepping: only when `at_rest()` and no arm moves, when
  /// stepping would change nothing.
  void skip_to(double t_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double time_s_ = 0;
};

}  // namespace mrs::sim
