#include "ros2_options.hpp"

namespace mrs::app {

void add_ros2_options(CLI::App& cmd, Ros2Args& a) {
  cmd.add_flag("--ros2", a.publish,
               "Publish the cell for ROS 2 viewers (RViz2, Foxglove) over DDS on --domain: "
               "/tf_static (the robots' bases and the locations under 'world'), /tf (each "
               "object's solid), /mrs/markers (visualization_msgs/MarkerArray: solids, "
               "wireframes, locations), /mrs/arms (the arms' capsules), each in-process robot's "
               "joint states and "
               "robot_description, /clock (unless the drivers' link publishes it), and the "
               "operator messages on /mrs/operator "
               "(docs/ros2.md). The network is Cyclone DDS's own configuration "
               "(CYCLONEDDS_URI)");
  cmd.add_option("--record", a.record,
                 "Write a rosbag2 bag (sqlite3 storage, metadata.yaml) of the session into this "
                 "new folder: the clock, joint states, tf, markers, the operator messages and "
                 "what `mrs replay` needs; timestamps are the simulated time in ns. A folder that "
                 "exists and is not empty is refused");
}

void add_replay(CLI::App& app, CommandLine& cl, std::string& listen, bool& listen_given) {
  ReplayArgs& a = cl.replay;
  auto* replay = app.add_subcommand(
      "replay",
      "Play a bag of `mrs run|serve --record` back into the page of `mrs serve`, watch-only: the "
      "page shows the recorded session (its scene, the robots and parts moving, the tasks, "
      "plans, steps and requests) as a live server would have sent them, paced by the bag's "
      "simulated time. Prints the address to open; once the recording has played, the page "
      "stays until Ctrl-C. No page may act, also away from loopback.");
  replay->add_option("dir", a.dir, "The bag's folder (with metadata.yaml)")->required();
  replay->add_option("--listen", listen, "HOST:PORT to listen on (port 0: any free one)")
      ->default_str("127.0.0.1:8080")
      ->each([&listen_given](const std::string&) { listen_given = true; });
  replay->add_option("--speed", a.speed, "Recorded seconds per wall-clock second")
      ->check(CLI::Range(0.01, 1000.0))
      ->default_val(1.0);
  replay->add_option("--web-root", a.web_root,
                     "The page's folder (default: $MRS_WEB_ROOT, else " + web_root() + ")");
  replay->callback([&cl] { cl.command = CommandLine::Command::kReplay; });
}

}  // namespace mrs::app
