#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace mrs::core {

/// A workcell as plain data: what the scenario declares (robots' tools, payloads and
/// capabilities; objects' sizes, masses, grip points and welding spots; named locations) and the
/// state of one instant (poses, what each robot holds). The simulation produces it from the
/// physics; the planner copies it into a projection and plans against that. No behaviour beyond
/// lookups: geometry that needs the robots' kinematics goes through `core::Kinematics`.
///
/// Units: metres, kilograms, seconds; poses in the workcell frame, z up.

/// An end effector mounted on a robot.
struct ToolSpec {
  std::string name;  ///< e.g. "gripper", "torch"
  std::string kind;  ///< "gripper" or "welding_torch" (grip points and spots name kinds)
  /// Welding processes a torch can do (e.g. "arc"); empty for a gripper.
  std::vector<std::string> processes;
  /// The largest object (longest side) the tool may carry safely.
  double max_object_m = 1.0;
  /// The tool centre point in the frame of the URDF's tip link (identity: the tip is the TCP).
  /// Tool poses everywhere in MRS are TCP poses, x pointing out of the tool.
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
};

struct RobotSpec {
  std::string id;
  std::string urdf;  ///< the URDF file it was loaded from (for reports)
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  std::vector<ToolSpec> tools;
  double payload_kg = 0;
  /// What the robot may be asked to do: "grasp", "weld", ...
  std::vector<std::string> capabilities;
  bool available = true;
  /// Where the tool is with the joints at home (the scenario's `home`): where a robot goes
  /// to be out of the way.
  Eigen::Isometry3d home_tool_pose = Eigen::Isometry3d::Identity();
  // State of the instant.
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();
  std::optional<std::string> holding;

  [[nodiscard]] bool can(const std::string& capability) const;
  [[nodiscard]] const ToolSpec* tool(const std::string& name) const;
};

/// Where a gripper may take an object, in the object's frame; x is the approach direction (a
/// top grasp has x pointing down).
struct GripPointSpec {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// Tool kinds that may use it; empty means any gripper.
  std::vector<std::string> tools;
};

/// A spot where an object may be welded, in the object's frame.
struct WeldingSpotSpec {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::string process = "arc";
};

struct ObjectSpec {
  std::string id;
  std::string kind;  ///< "metal_part", "composite", "obstacle", "pallet", ...
  Eigen::Vector3d size_m = Eigen::Vector3d::Constant(0.1);  ///< a box, centred on its pose
  double mass_kg = 1;
  std::vector<GripPointSpec> grip_points;
  std::vector<WeldingSpotSpec> welding_spots;
  std::vector<std::string> parts;  ///< a composite: the objects it was welded from
  /// A composite: how far apart its parts' nearest welding spots were when the simulation
  /// welded them (the simulation's record; the planner's own projected welds have the planned
  /// gap). None: no weld made it.
  std::optional<double> weld_gap_m;
  bool fixed = false;  ///< part of the cell (a pallet): never moved, never blocks
  // State of the instant.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();       ///< the solid (physical) body
  Eigen::Isometry3d wireframe = Eigen::Isometry3d::Identity();  ///< the operator's intent
};

/// A named box in the cell: a welding location, a pallet, a parking place.
struct LocationSpec {
  std::string name;
  std::string kind;  ///< "welding", "pallet", "parking", ...
  Eigen::Isometry3d center = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();

  [[nodiscard]] bool contains(const Eigen::Vector3d& point) const;
};

struct WorkcellModel {
  std::vector<RobotSpec> robots;
  std::vector<ObjectSpec> objects;
  std::vector<LocationSpec> locations;

  [[nodiscard]] const RobotSpec* robot(const std::string& id) const;
  [[nodiscard]] const ObjectSpec* object(const std::string& id) const;
  [[nodiscard]] const LocationSpec* location(const std::string& name) const;
  [[nodiscard]] RobotSpec* robot(const std::string& id);
  [[nodiscard]] ObjectSpec* object(const std::string& id);
};

/// Where a drag puts an object's wireframe (the centre of its box): the one rule, for the
/// script, the live operator and the simulation. At `point` + `offset` when the operator gave a
/// point; else resting on the floor of `location` (its centre) + `offset`: the centre raised by
/// half the height of the object's box (`box_size`) as the object stands (`orientation`, the
/// solid's: a part turned on its side rests on its side).
[[nodiscard]] Eigen::Vector3d drag_destination(const LocationSpec& location,
                                               const Eigen::Vector3d& offset,
                                               const Eigen::Matrix3d& orientation,
                                               const Eigen::Vector3d& box_size);
[[nodiscard]] inline Eigen::Vector3d drag_destination(const Eigen::Vector3d& point,
                                                      const Eigen::Vector3d& offset) {
  return point + offset;
}

/// The heading of an orientation about the cell's vertical axis (z), radians in [-pi, pi]: the
/// angle of the object's x axis seen from above (the yaw of its z-y-x Euler angles). For an
/// object whose x axis stands vertical, the angle of its y axis less a quarter turn.
[[nodiscard]] double yaw_of(const Eigen::Matrix3d& orientation);
/// `orientation` turned about the cell's vertical axis until its heading is `yaw_rad` (a finite
/// angle): its tilt is kept, so a part on its side stays on its side.
[[nodiscard]] Eigen::Matrix3d with_yaw(const Eigen::Matrix3d& orientation, double yaw_rad);

/// The id a weld gives the composite of `a` and `b` ("a+b"): the planner names it in the weld
/// step, the simulation creates it, deduction starts tracking it.
[[nodiscard]] std::string composite_id(const std::string& a, const std::string& b);

/// The kind of an object a weld made.
inline constexpr const char* kCompositeKind = "composite";

/// What a weld makes of parts `a` and `b` standing at `pose_a` and `pose_b`: the one definition
/// of a composite, for the planner's projected welds and the simulation's real ones.
/// - id `id`, kind `kCompositeKind`, parts {a, b}, mass the sum of theirs;
/// - its frame: the axes of `a`, the origin at the centre of the box that bounds both parts
///   (`size_m` is that box), so the composite's box is centred on its pose like every object's;
/// - the parts' grip points and welding spots, now in that frame, named "part/point";
/// - `weld_gap_m`: how far apart the parts' nearest welding spots are at these poses.
/// `pose` and `wireframe` are set to the composite's frame in the cell.
[[nodiscard]] ObjectSpec compose(const std::string& id, const ObjectSpec& a,
                                 const Eigen::Isometry3d& pose_a, const ObjectSpec& b,
                                 const Eigen::Isometry3d& pose_b);

}  // namespace mrs::core
