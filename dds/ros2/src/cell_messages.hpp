#pragma once

// The ROS 2 messages of the cell (docs/ros2.md) as samples of the types idlc generated from
// dds/idl, each owning what its pointers point at: written to DDS as they are, and serialized
// by Cyclone's own serializer for a bag. Private to mrs::ros2 (Cyclone's C types stay out of
// its public headers); tests/ros2 include it to decode the bytes by hand.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "mrs/sim/robot_model.hpp"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace mrs::ros2::msgs {

/// Seconds as builtin_interfaces/Time (nanoseconds rounded, carried into the seconds).
[[nodiscard]] builtin_interfaces_msg_dds__Time_ to_time(double s);
/// Seconds as the bag's nanoseconds.
[[nodiscard]] std::int64_t to_ns(double s);

/// The CDR_LE encapsulation (00 01 00 00), then the sample's XCDR1 stream: the bytes DDS
/// carries and rosbag2 stores.
[[nodiscard]] std::vector<std::uint8_t> serialize(const void* sample,
                                                  const dds_topic_descriptor_t& desc);

/// One transform of a TFMessage: `child` in `parent`.
struct Frame {
  std::string parent, child;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

class TfSample {
 public:
  TfSample(double stamp_s, std::vector<Frame> frames);
  TfSample(const TfSample&) = delete;
  TfSample& operator=(const TfSample&) = delete;
  [[nodiscard]] const tf2_msgs_msg_dds__TFMessage_& msg() const { return msg_; }

 private:
  std::vector<Frame> frames_;
  std::vector<geometry_msgs_msg_dds__TransformStamped_> transforms_;
  tf2_msgs_msg_dds__TFMessage_ msg_{};
};

class JointStateSample {
 public:
  JointStateSample(double stamp_s, const std::vector<std::string>& names, const Eigen::VectorXd& q);
  JointStateSample(const JointStateSample&) = delete;
  JointStateSample& operator=(const JointStateSample&) = delete;
  [[nodiscard]] const sensor_msgs_msg_dds__JointState_& msg() const { return msg_; }

 private:
  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;
  std::vector<double> position_;
  std::string frame_;
  sensor_msgs_msg_dds__JointState_ msg_{};
};

class StringSample {
 public:
  explicit StringSample(std::string text);
  StringSample(const StringSample&) = delete;
  StringSample& operator=(const StringSample&) = delete;
  [[nodiscard]] const std_msgs_msg_dds__String_& msg() const { return msg_; }

 private:
  std::string text_;
  std_msgs_msg_dds__String_ msg_{};
};

[[nodiscard]] rosgraph_msgs_msg_dds__Clock_ clock_sample(double time_s);

/// visualization_msgs/Marker's type and action constants.
inline constexpr std::int32_t kCube = 1, kSphere = 2, kCylinder = 3, kLineList = 5;
inline constexpr std::int32_t kAdd = 0, kDeleteAll = 3;

/// One marker as MRS draws the cell: a box (CUBE) or lines (LINE_LIST, pairs of points).
struct MarkerSpec {
  std::string frame;  ///< its header's frame_id
  std::string ns;
  std::int32_t type = kCube;
  std::int32_t action = kAdd;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  std::array<float, 4> rgba{1, 1, 1, 1};
  bool frame_locked = false;
  std::vector<Eigen::Vector3d> points;
};

/// A MarkerArray; each marker's id is its index in `markers`.
class MarkerArraySample {
 public:
  MarkerArraySample(double stamp_s, std::vector<MarkerSpec> markers);
  MarkerArraySample(const MarkerArraySample&) = delete;
  MarkerArraySample& operator=(const MarkerArraySample&) = delete;
  [[nodiscard]] const visualization_msgs_msg_dds__MarkerArray_& msg() const { return msg_; }

 private:
  std::vector<MarkerSpec> specs_;
  std::deque<std::vector<geometry_msgs_msg_dds__Point_>> points_;
  std::string empty_;
  std::vector<visualization_msgs_msg_dds__Marker_> markers_;
  visualization_msgs_msg_dds__MarkerArray_ msg_{};
};

/// The 12 edges of a box of `size` centred at `center` in a frame posed `pose`, as the 24
/// points of a LINE_LIST in the parent frame.
/// The frame each segment of `chain` ends in (the base's frame) for joint values `q`: the
/// previous one times the segment's origin times its joint's motion (sim::RobotModel::Segment),
/// with Eigen alone (orocos-kdl's joints cache their last pose: not to be called from two
/// threads, see cell_publisher.cpp).
[[nodiscard]] std::vector<Eigen::Isometry3d> segment_frames(
    const std::vector<sim::RobotModel::Segment>& chain, const Eigen::VectorXd& q);

/// A capsule from `a` to `b` of `radius` as a CYLINDER along it and a SPHERE at each end.
void add_capsule(std::vector<MarkerSpec>& out, const std::string& frame, const std::string& ns,
                 const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                 const std::array<float, 4>& rgba);

[[nodiscard]] std::vector<Eigen::Vector3d> box_edges(const Eigen::Isometry3d& pose,
                                                     const Eigen::Vector3d& center,
                                                     const Eigen::Vector3d& size);

}  // namespace mrs::ros2::msgs
