// `mrs run --ros2` publishes the cell over Cyclone DDS as ROS 2 names and types it (docs/ros2.md):
// a reader in the test, with the QoS a ROS 2 tool asks for (tf2's listeners, RViz2's displays,
// a sim-time node's best-effort /clock), on a loopback-only domain of the test's own
// (config/dds/loopback.xml), gets /tf_static, /tf, the markers, a robot's joint states and
// robot_description and the clock from a live session's process, each from one writer.

#include <dds/dds.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/processes.hpp"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace mrs::testing {
namespace {

/// `mrs run --operator jsonl --unpaced --ros2` on `domain`: a live session that waits for its
/// operator on standard input (a pipe the test holds) and publishes the cell meanwhile.
class LiveSession {
 public:
  explicit LiveSession(std::uint32_t domain) {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    std::vector<std::string> args = {MRS_CLI,      "run",      "-q",
                                     "--operator", "jsonl",    "--unpaced",
                                     "--ros2",     "--domain", std::to_string(domain)};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(::posix_spawn(&pid_, MRS_CLI, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[0]);
    input_ = fds[1];
  }
  ~LiveSession() {
    if (input_ >= 0) ::close(input_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;
  /// Ends the operator's input; the session's exit code (-1 if it has not ended in 20 s).
  int end() {
    ::close(input_);
    input_ = -1;
    int status = 0;
    for (int i = 0; i < 400; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = 0;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  pid_t pid_ = 0;
  int input_ = -1;
};

struct Reader {
  dds_entity_t reader = 0;
  int samples = 0;
};

Reader read(dds_entity_t participant, const dds_topic_descriptor_t* desc, const char* name,
            bool reliable, bool transient_local, int depth) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_durability(qos,
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  const auto topic = dds_create_topic(participant, desc, name, nullptr, nullptr);
  Reader r{dds_create_reader(participant, topic, qos, nullptr), 0};
  dds_delete_qos(qos);
  EXPECT_GT(r.reader, 0) << name;
  return r;
}

/// Takes what has come; calls `f` with each valid sample.
template <typename T, typename F>
void take(Reader& r, F&& f) {
  std::array<void*, 16> samples{};
  std::array<dds_sample_info_t, 16> infos{};
  const int n = dds_take(r.reader, samples.data(), infos.data(), samples.size(), samples.size());
  for (int i = 0; i < n; ++i) {
    if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
    ++r.samples;
    f(*static_cast<const T*>(samples[static_cast<std::size_t>(i)]));
  }
  if (n > 0) dds_return_loan(r.reader, samples.data(), n);
}

int writers_of(const Reader& r) {
  dds_subscription_matched_status_t st{};
  dds_get_subscription_matched_status(r.reader, &st);
  return static_cast<int>(st.current_count);
}

TEST(Ros2DdsTest, ALiveSessionPublishesTheCellForRos2ViewersOnItsDomain) {
  const auto domain = loopback_domain();
  const dds_entity_t p = dds_create_participant(domain, nullptr, nullptr);
  ASSERT_GT(p, 0);
  // As tf2's listeners, RViz2's MarkerArray and RobotModel displays (latched), a joint-state
  // subscriber (ROS 2's default: reliable, volatile, 10), and a sim-time node's /clock.
  auto tf_static = read(p, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf_static", true, true, 1);
  auto tf = read(p, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", true, false, 100);
  auto markers =
      read(p, &visualization_msgs_msg_dds__MarkerArray__desc, "rt/mrs/markers", true, true, 1);
  auto arms =
      read(p, &visualization_msgs_msg_dds__MarkerArray__desc, "rt/mrs/arms", true, false, 1);
  auto joints =
      read(p, &sensor_msgs_msg_dds__JointState__desc, "rt/robot_1/joint_states", true, false, 10);
  auto urdf =
      read(p, &std_msgs_msg_dds__String__desc, "rt/robot_1/robot_description", true, true, 1);
  auto clock = read(p, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", false, false, 1);
  LiveSession session(domain);

  std::set<std::string> static_frames, frames, solids;
  std::size_t joint_names = 0;
  bool is_urdf = false;
  int wireframes = 0;
  std::size_t arm_markers = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (;;) {
    take<tf2_msgs_msg_dds__TFMessage_>(tf_static, [&](const auto& m) {
      for (std::uint32_t i = 0; i < m.transforms._length; ++i) {
        EXPECT_STREQ(m.transforms._buffer[i].header.frame_id, "world");
        static_frames.insert(m.transforms._buffer[i].child_frame_id);
      }
    });
    take<tf2_msgs_msg_dds__TFMessage_>(tf, [&](const auto& m) {
      for (std::uint32_t i = 0; i < m.transforms._length; ++i)
        frames.insert(m.transforms._buffer[i].child_frame_id);
    });
    take<visualization_msgs_msg_dds__MarkerArray_>(markers, [&](const auto& m) {
      ASSERT_GT(m.markers._length, 0U);
      EXPECT_EQ(m.markers._buffer[0].action, 3);  // DELETEALL first
      wireframes = 0;
      for (std::uint32_t i = 0; i < m.markers._length; ++i) {
        const auto& k = m.markers._buffer[i];
        if (std::string(k.ns) == "solids") solids.insert(k.header.frame_id);
        if (std::string(k.ns) == "wireframes") ++wireframes;
      }
    });
    take<visualization_msgs_msg_dds__MarkerArray_>(
        arms, [&](const auto& m) { arm_markers = m.markers._length; });
    take<sensor_msgs_msg_dds__JointState_>(joints,
                                           [&](const auto& m) { joint_names = m.name._length; });
    take<std_msgs_msg_dds__String_>(urdf, [&](const auto& m) {
      is_urdf = std::string(m.data).find("<robot") != std::string::npos;
    });
    take<rosgraph_msgs_msg_dds__Clock_>(clock, [](const auto& m) { EXPECT_GE(m.clock.sec, 0); });
    const bool all = tf_static.samples > 0 && tf.samples > 0 && markers.samples > 0 &&
                     arms.samples > 0 && joints.samples > 0 && urdf.samples > 0 &&
                     clock.samples > 0;
    if (all || std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GT(tf_static.samples, 0);
  EXPECT_GT(tf.samples, 0);
  EXPECT_GT(markers.samples, 0);
  EXPECT_GT(arm_markers, 3U * 3);  // three arms of a few capsules each
  EXPECT_GT(joints.samples, 0);
  EXPECT_GT(urdf.samples, 0);
  EXPECT_GT(clock.samples, 0);
  // The case study: three robots' bases and four locations; four objects.
  EXPECT_EQ(static_frames,
            (std::set<std::string>{"robot_1/base_link", "robot_2/base_link", "robot_3/base_link",
                                   "welding_location", "pallet_top", "parking_1", "parking_2"}));
  const std::set<std::string> objects{"metal_part_1", "metal_part_2", "obstacle", "pallet"};
  EXPECT_EQ(frames, objects);
  EXPECT_EQ(solids, objects);
  EXPECT_EQ(wireframes, 4);
  EXPECT_EQ(joint_names, 6U);
  EXPECT_TRUE(is_urdf);
  // One writer each: the session's.
  for (const auto* r : {&tf_static, &tf, &markers, &arms, &joints, &urdf, &clock})
    EXPECT_EQ(writers_of(*r), 1);
  EXPECT_EQ(session.end(), 0);
  dds_delete(p);
}

}  // namespace
}  // namespace mrs::testing
