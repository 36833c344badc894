#pragma once

/// The session's cell for ROS 2 tools (docs/ros2.md): over Cyclone DDS as ROS 2 names and types
/// them (`mrs run|serve --ros2`), and into a rosbag2 bag (`--record DIR`). From the simulation's
/// snapshots (sim::PublishedWorld) and the session's messages to its operators: `/tf_static`
/// (the robots' bases and the locations under `world`), `/tf` (each object's solid), markers of
/// the solids, wireframes and locations, the arms' capsules (`/mrs/arms`), each robot's joint
/// states and robot_description, the clock, and the operator protocol's messages as JSON
/// strings. The bag also holds what the page of `mrs serve` needs to show the session again
/// (`mrs replay`): the scene at the start and the state frames.
///
/// Frames (tf, joint states, arms, clock, state) follow simulated time: one at most every 1/30 s
/// of it (`frame_hz`), and the last state before the clock stands. DDS, sqlite3 and the work of
/// serializing are on a thread of the publisher's own: the simulation's strand only hands the
/// snapshot over. Cyclone and sqlite3 stay in the .cpp files.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "mrs/config/scenario.hpp"
#include "mrs/core/result.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::ros2 {

struct CellOptions {
  bool dds = false;  ///< publish over DDS (--ros2)
  std::uint32_t domain = 0;
  std::string record_dir;  ///< write a bag here (--record); empty: none
  /// Robots whose drivers publish their joint states and robot_description themselves (and
  /// the session's clock goes out on rt/clock already): not published again over DDS. The bag
  /// has every robot's, as the simulation's twin has them.
  std::set<std::string> remote_robots;
  std::string joint_prefix;  ///< dds::joint_prefix's pattern ({robot}_), for every robot
  double frame_hz = 30;      ///< frames per second of simulated time, at most
};

/// One ROS 2 topic the cell publishes, for the docs and the tests.
struct CellTopic {
  std::string name;  ///< ROS 2's name (/tf); the DDS topic is "rt" + name
  std::string type;  ///< tf2_msgs/msg/TFMessage
  bool reliable = true, transient_local = false;
  int depth = 10;  ///< keep last
  bool dds = true, bag = true;
};

class CellPublisher {
 public:
  /// Opens the DDS participant and the bag as `options` ask, and observes `world` (before the
  /// simulation starts publishing). The bag's folder is refused if it exists and is not empty.
  [[nodiscard]] static core::Result<std::unique_ptr<CellPublisher>> start(
      const config::Scenario& scenario, CellOptions options,
      std::shared_ptr<sim::PublishedWorld> world);
  /// finish(), if not done.
  ~CellPublisher();
  CellPublisher(const CellPublisher&) = delete;
  CellPublisher& operator=(const CellPublisher&) = delete;

  /// A message of the session to its operators (session::RunOptions::output), from any thread:
  /// on /mrs/operator, stamped with the simulated time of the latest snapshot.
  void operator_message(const nlohmann::json& message);
  /// Publishes the last snapshot, stops observing the world (call once the simulation has
  /// stopped), closes the bag (its metadata.yaml) and the participant. The bag's problems.
  [[nodiscard]] core::Status finish();
  /// The topics as they are published for this cell.
  [[nodiscard]] std::vector<CellTopic> topics() const;

 private:
  struct Impl;
  explicit CellPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrs::ros2
