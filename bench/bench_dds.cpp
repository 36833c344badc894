// bench_dds: robots over DDS (docs/dds.md), on loopback (config/dds/loopback.xml), on a domain
// whose ports are free.
//
//   dds_command_rtt_p50_us, _p99_us     a primitive command (a grasp, which the driver answers at
//                                        once) from the session's link to a `mrs robot` process
//                                        and its report back, --commands of them one at a time
//   inproc_command_rtt_p50_us, _p99_us  the same command through the in-memory link to a driver
//                                        actor on ThreadPoolRuntime(2): the in-process actor hop
//   dds_over_inproc_rtt_p50             the ratio of the two medians, same run
//   joint_states_offered_per_s          100 joint-state topics (rt/bench_<i>/joint_states, 6
//                                        joints: no driver's topic, so that the robot drivers'
//                                        own states are not counted) written at 100 Hz each by a
//                                        child process
//   joint_states_received_per_s         taken by the session's side, in this process
//   joint_states_lost_pct               offered - received, over offered
//   joint_state_latency_p50_ms, _p99_ms from its stamp (the writer's clock) to its take here
//   casestudy_wall_s_inproc             the shipped case study, robots in the process (median of
//                                        --runs), ThreadPoolRuntime(2)
//   casestudy_wall_s_dds                the same with robot_1..3 in three `mrs robot` processes
//   casestudy_dds_over_inproc           the ratio, same run
//   driver_killed_to_gone_ms            robot_3's driver killed (SIGKILL) to the session's link
//                                        telling it gone (its liveliness lapsed), against
//   driver_lease_ms                     the lease
//   driver_started_to_back_ms           the driver started again (a new process) to back
//   motion_latency_sim_p50_ms, _p99_ms  a move sent to robot_1's `mrs robot` (the simulated
//                                        controller) to the first report of the arm moving,
//                                        --moves of them one at a time, each to its end
//   motion_latency_ros2_control_p50_ms, _p99_ms  the same through `--controller ros2_control`
//                                        to a fake ros2_control robot (tests/dds/
//                                        fake_ros2_control.cpp, built with the benchmarks) whose
//                                        cycle is 1 kHz (a controller_manager's update rate):
//                                        trajectory, a cycle to take it, one to move, its joint
//                                        state, the report
//   motion_latency_ros2_control_over_sim the ratio of the medians, same run
//   controller_killed_to_gone_ms        the fake robot killed (SIGKILL) to the session's link
//                                        telling robot_1 gone: its driver asserts its liveliness
//                                        only as the robot's joint states come (lease 500 ms)
//
// Usage: bench_dds [--commands N] [--runs N] [--seconds S] [--moves N]
// Also, as its own child: bench_dds --publish DOMAIN TOPICS HZ SECONDS

#include <dds/dds.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "bench_common.hpp"
#include "dds/processes.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/dds/memory_link.hpp"
#include "mrs/session/session.hpp"
#include "sensor_msgs/msg/JointState.h"

namespace {

using mrs::bench::Clock;
using mrs::bench::percentile;
using mrs::bench::result;
using namespace mrs;

double wall_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

/// Sends `n` grasps to robot_1's driver over `link`, one at a time: each round trip in us.
std::vector<double> round_trips(dds::SessionLink& link, int n, int dof) {
  std::mutex mu;
  std::condition_variable cv;
  std::uint64_t answered = 0;
  link.attach("robot_1", dds::SessionLink::Handlers{[&](sim::DriveReport r) {
                                                      std::lock_guard lock(mu);
                                                      answered = std::max(answered, r.id);
                                                      cv.notify_all();
                                                    },
                                                    [](bool, const std::string&) {}});
  std::vector<double> us;
  static std::uint64_t next_id = 0;  // a driver takes each id once
  for (int i = 0; i < n; ++i) {
    sim::DriveStep s;
    s.id = ++next_id;
    s.robot = "robot_1";
    s.primitive.kind = core::StepKind::kGrasp;
    s.primitive.object = core::ObjectId{"metal_part_2"};
    s.from = Eigen::VectorXd::Zero(dof);
    const auto t0 = Clock::now();
    link.send(s);
    std::unique_lock lock(mu);
    if (!cv.wait_for(lock, std::chrono::seconds(10), [&] { return answered >= s.id; })) {
      spdlog::error("no answer to command {} within 10 s", s.id);
      break;
    }
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  return us;
}

/// `n` moves of robot_1 over `link`, between `a` and `b`, one at a time, each waited for to its
/// end: the milliseconds from each command to the first report of the arm off where it stood
/// (as the last move's end reported it: a real arm ends within its tolerance, not on the goal).
/// `alive` hears the driver's liveliness for as long as the link lives.
std::vector<double> motion_latencies(dds::SessionLink& link, int n, const Eigen::VectorXd& a,
                                     const Eigen::VectorXd& b, std::function<void(bool)> alive) {
  struct Seen {  // shared with the link's handlers, which may outlive this call
    std::mutex mu;
    std::condition_variable cv;
    std::uint64_t id = 0;
    std::optional<Clock::time_point> moved;
    bool ended = false;
    Eigen::VectorXd from, stood;
  };
  auto seen = std::make_shared<Seen>();
  seen->from = seen->stood = a;
  link.attach("robot_1", dds::SessionLink::Handlers{
                             [seen](sim::DriveReport r) {
                               std::lock_guard lock(seen->mu);
                               if (r.id != seen->id) return;
                               if (!seen->moved && r.joints.size() == seen->from.size() &&
                                   (r.joints - seen->from).cwiseAbs().maxCoeff() > 1e-6)
                                 seen->moved = Clock::now();
                               if (r.status != sim::DriveReport::Status::kRunning) {
                                 seen->ended = true;
                                 seen->stood = r.joints;
                               }
                               seen->cv.notify_all();
                             },
                             [alive = std::move(alive)](bool up, const std::string&) {
                               if (alive) alive(up);
                             }});
  link.send(sim::DriveClock{1e9});  // no bound of simulated time
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    sim::DriveStep s;
    s.robot = "robot_1";
    s.primitive.kind = core::StepKind::kMoveTo;
    s.from = i % 2 == 0 ? a : b;
    s.goal = i % 2 == 0 ? b : a;
    Clock::time_point t0;
    {
      std::lock_guard lock(seen->mu);
      s.id = seen->id = static_cast<std::uint64_t>(i) + 1;
      seen->moved.reset();
      seen->ended = false;
      seen->from = seen->stood;
      t0 = Clock::now();
    }
    link.send(s);
    std::unique_lock lock(seen->mu);
    if (!seen->cv.wait_for(lock, std::chrono::seconds(10), [&] { return seen->ended; }) ||
        !seen->moved) {
      spdlog::error("move {} did not move or end within 10 s", s.id);
      break;
    }
    ms.push_back(std::chrono::duration<double, std::milli>(*seen->moved - t0).count());
  }
  return ms;
}

/// The command-to-motion figures: robot_1's driver with the simulated controller, and with
/// ros2_control before a fake robot.
int command_to_motion(const config::Scenario& scenario, int moves) {
  const Eigen::VectorXd home = scenario.home.at("robot_1");
  Eigen::VectorXd other = home;
  const auto& joints = scenario.robot_models.at("robot_1")->joints();
  for (Eigen::Index j = 0; j < other.size(); ++j) {
    const auto& l = joints[static_cast<std::size_t>(j)];
    other[j] = std::clamp(home[j] + 0.3, l.lower, l.upper);
  }
  std::shared_ptr<dds::SessionLink> link;  // the last one measured over, kept
  const auto measure = [&](testing::DriverProcesses& drivers,
                           std::function<void(bool)> alive) -> std::vector<double> {
    dds::CycloneOptions c;
    c.domain = drivers.domain();
    auto made = dds::make_session_link(c, {"robot_1"});
    if (!made || !(*made)->wait_for({"robot_1"}, std::chrono::seconds(30)).empty()) return {};
    link = *made;
    return motion_latencies(*link, moves, home, other, std::move(alive));
  };
  // One driver process at a time: the process helper's domain is the first whose ports are free,
  // and the participants of this configuration do not all take fixed ports.
  std::vector<double> sim;
  {
    testing::DriverProcesses sim_drivers(scenario.file);
    sim_drivers.start("robot_1");
    sim = measure(sim_drivers, {});
    link.reset();
  }
  // A goal tolerance of a micro-radian: each move ends with the fake robot on its goal, so the
  // next one's first motion is not the last one's settling.
  testing::DriverProcesses drivers(scenario.file,
                                   {"--controller", "ros2_control", "--goal-tolerance", "1e-6"});
  std::string names, at;
  for (const auto& n : dds::joint_names(*scenario.robot_models.at("robot_1")))
    names += (names.empty() ? "" : ",") + n;
  for (Eigen::Index j = 0; j < home.size(); ++j)
    at += fmt::format("{}{:.17g}", j ? "," : "", home[j]);
  const auto robot =
      fmt::format("{} --domain {} --namespace /robot_1 --joints {} --initial {} --rate 1000",
                  MRS_FAKE_ROS2_CONTROL, drivers.domain(), names, at);
  std::vector<std::string> args = {MRS_FAKE_ROS2_CONTROL,
                                   "--domain",
                                   std::to_string(drivers.domain()),
                                   "--namespace",
                                   "/robot_1",
                                   "--joints",
                                   names,
                                   "--initial",
                                   at,
                                   "--rate",
                                   "1000"};
  const pid_t pid = testing::spawn(args);
  if (pid == 0) {
    fmt::print(stderr, "the fake ros2_control robot did not start: {}\n", robot);
    return 1;
  }
  drivers.start("robot_1");
  std::mutex mu;
  std::condition_variable cv;
  bool up = true;
  const auto ros2 = measure(drivers, [&](bool a) {
    std::lock_guard lock(mu);
    up = a;
    cv.notify_all();
  });
  // The robot goes away (killed: no goodbye): until the session's link says robot_1 is gone.
  const auto t0 = Clock::now();
  testing::kill_now(pid);
  double gone_ms = -1;
  {
    std::unique_lock lock(mu);
    if (cv.wait_for(lock, std::chrono::seconds(30), [&] { return !up; }))
      gone_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  link.reset();
  if (sim.size() != static_cast<std::size_t>(moves)) return 1;
  result("motion_latency_sim_p50_ms", percentile(sim, 0.5), "ms");
  result("motion_latency_sim_p99_ms", percentile(sim, 0.99), "ms");
  if (ros2.size() != static_cast<std::size_t>(moves)) return 1;
  result("motion_latency_ros2_control_p50_ms", percentile(ros2, 0.5), "ms");
  result("motion_latency_ros2_control_p99_ms", percentile(ros2, 0.99), "ms");
  result("motion_latency_ros2_control_over_sim", percentile(ros2, 0.5) / percentile(sim, 0.5), "x");
  if (gone_ms < 0) {
    fmt::print(stderr, "robot_1 was not gone within 30 s of its controller's end\n");
    return 1;
  }
  result("controller_killed_to_gone_ms", gone_ms, "ms");
  return 0;
}

int publish(std::uint32_t domain, int topics, double hz, double seconds) {
  const dds_entity_t pp = dds_create_participant(domain, nullptr, nullptr);
  if (pp < 0) return 1;
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  std::vector<dds_entity_t> writers;
  for (int i = 0; i < topics; ++i) {
    const auto name = fmt::format("rt/bench_{}/joint_states", i + 1);
    const auto t =
        dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc, name.c_str(), q, nullptr);
    writers.push_back(dds_create_writer(pp, t, q, nullptr));
  }
  dds_delete_qos(q);
  // Wait (bounded) until the reader side has matched every writer.
  for (int w = 0; w < 500; ++w) {
    bool all = true;
    for (auto wr : writers) {
      dds_publication_matched_status_t st{};
      dds_get_publication_matched_status(wr, &st);
      all = all && st.current_count > 0;
    }
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::vector<std::string> names = {"joint_1", "joint_2", "joint_3",
                                    "joint_4", "joint_5", "joint_6"};
  std::vector<char*> name_ptrs;
  for (auto& n : names) name_ptrs.push_back(n.data());
  std::vector<double> position(6, 0.1);
  std::string frame;
  sensor_msgs_msg_dds__JointState_ msg{};
  msg.header.frame_id = frame.data();
  msg.name = {6, 6, name_ptrs.data(), false};
  msg.position = {6, 6, position.data(), false};
  const auto period = std::chrono::duration<double>(1.0 / hz);
  const auto start = Clock::now();
  std::uint64_t written = 0;
  for (std::int64_t k = 0; static_cast<double>(k) / hz < seconds; ++k) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(k * period));
    const double now = wall_now_s();
    msg.header.stamp.sec = static_cast<std::int32_t>(now);
    msg.header.stamp.nanosec = static_cast<std::uint32_t>((now - std::floor(now)) * 1e9);
    for (auto wr : writers) {
      if (dds_write(wr, &msg) == DDS_RETCODE_OK) ++written;
    }
  }
  fmt::print("written {}\n", written);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the last ones be acked
  dds_delete(pp);
  return 0;
}

struct Taken {
  std::atomic<std::uint64_t> count{0};
  std::mutex mu;
  std::vector<double> latency_ms;
  double since_s = 0;                // the wall clock when the child was started
  std::uint64_t stamped_before = 0;  // samples stamped before it: not the child's
};

void on_state(dds_entity_t reader, void* arg) {
  auto* taken = static_cast<Taken*>(arg);
  void* samples[64] = {};
  dds_sample_info_t infos[64];
  for (;;) {
    const int n = dds_take(reader, samples, infos, 64, 64);
    if (n <= 0) return;
    const double now = wall_now_s();
    std::lock_guard lock(taken->mu);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
      const double stamp = m->header.stamp.sec + m->header.stamp.nanosec * 1e-9;
      if (stamp < taken->since_s) {
        ++taken->stamped_before;
        continue;
      }
      taken->latency_ms.push_back((now - stamp) * 1e3);
      taken->count.fetch_add(1);
    }
    dds_return_loan(reader, samples, n);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_dds: robots over DDS on loopback"};
  int commands = 2000;
  int runs = 3;
  double seconds = 5;
  int moves = 100;
  std::vector<double> publish_args;
  app.add_option("--commands", commands, "Primitive commands per round-trip measurement");
  app.add_option("--moves", moves, "Moves per command-to-motion measurement");
  app.add_option("--runs", runs, "Case-study runs per mode (the median is reported)");
  app.add_option("--seconds", seconds, "Seconds of joint states at 100 Hz");
  app.add_option("--publish", publish_args, "(internal) DOMAIN TOPICS HZ SECONDS")->expected(4);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  if (!publish_args.empty()) {
    return publish(static_cast<std::uint32_t>(publish_args[0]), static_cast<int>(publish_args[1]),
                   publish_args[2], publish_args[3]);
  }

  auto scenario = config::load_scenario(config::shipped_scenario(MRS_SOURCE_DIR));
  if (!scenario) {
    fmt::print(stderr, "{}", scenario.error().to_string());
    return 1;
  }
  const int dof = static_cast<int>(scenario->robot_models.at("robot_1")->dof());
  const std::vector<std::string> robots = {"robot_1", "robot_2", "robot_3"};
  // ---- command to motion, before the other figures' drivers are there
  if (const int rc = command_to_motion(*scenario, moves); rc != 0) return rc;

  testing::DriverProcesses drivers(scenario->file);
  fmt::print("domain {} on loopback ({})\n", drivers.domain(), std::getenv("CYCLONEDDS_URI"));

  // ---- command round trip: DDS to a process, and the in-process actor hop
  {
    actors::ThreadPoolRuntime rt(2);
    auto bus = dds::MemoryBus::make();
    rt.spawn<dds::DriverActor>({.name = "robot_1_driver"}, "robot_1",
                               scenario->robot_models.at("robot_1"), bus->driver("robot_1"));
    rt.wait_idle(std::chrono::seconds(10));
    auto link = bus->session();
    const auto inproc = round_trips(*link, commands, dof);
    rt.shutdown();
    drivers.start("robot_1");
    dds::CycloneOptions c;
    c.domain = drivers.domain();
    auto dlink = dds::make_session_link(c, {"robot_1"});
    if (!dlink || !(*dlink)->wait_for({"robot_1"}, std::chrono::seconds(30)).empty()) {
      fmt::print(stderr, "robot_1's driver did not come\n");
      return 1;
    }
    const auto remote = round_trips(**dlink, commands, dof);
    result("dds_command_rtt_p50_us", percentile(remote, 0.5), "us");
    result("dds_command_rtt_p99_us", percentile(remote, 0.99), "us");
    result("inproc_command_rtt_p50_us", percentile(inproc, 0.5), "us");
    result("inproc_command_rtt_p99_us", percentile(inproc, 0.99), "us");
    result("dds_over_inproc_rtt_p50", percentile(remote, 0.5) / percentile(inproc, 0.5), "x");
  }

  // ---- joint-state throughput: 100 topics at 100 Hz from a child process
  {
    constexpr int kTopics = 100;
    constexpr double kHz = 100;
    const dds_entity_t pp = dds_create_participant(drivers.domain(), nullptr, nullptr);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
    Taken taken;
    dds_listener_t* l = dds_create_listener(&taken);
    dds_lset_data_available(l, on_state);
    for (int i = 0; i < kTopics; ++i) {
      const auto name = fmt::format("rt/bench_{}/joint_states", i + 1);
      const auto t =
          dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc, name.c_str(), q, nullptr);
      dds_create_reader(pp, t, q, l);
    }
    dds_delete_listener(l);
    dds_delete_qos(q);
    const auto self = std::filesystem::read_symlink("/proc/self/exe").string();
    const auto cmd =
        fmt::format("{} --publish {} {} {} {}", self, drivers.domain(), kTopics, kHz, seconds);
    const auto t0 = Clock::now();
    {
      std::lock_guard lock(taken.mu);
      taken.since_s = wall_now_s();
    }
    FILE* child = popen(cmd.c_str(), "r");
    char line[128] = {};
    std::uint64_t written = 0;
    while (child && std::fgets(line, sizeof line, child)) {
      std::sscanf(line, "written %lu", &written);
    }
    if (child) pclose(child);
    const double wall = mrs::bench::seconds_since(t0);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto got = taken.count.load();
    {
      std::lock_guard lock(taken.mu);
      if (const auto why = mrs::bench::implausible(written, got, taken.stamped_before)) {
        fmt::print(stderr, "bench_dds: the joint-state figures cannot be true: {}\n", *why);
        return 1;
      }
    }
    result("joint_states_offered_per_s", static_cast<double>(written) / seconds, "1/s");
    result("joint_states_received_per_s", static_cast<double>(got) / seconds, "1/s");
    result("joint_states_lost_pct", mrs::bench::lost_percent(written, got), "%");
    {
      std::lock_guard lock(taken.mu);
      result("joint_state_latency_p50_ms", percentile(taken.latency_ms, 0.5), "ms");
      result("joint_state_latency_p99_ms", percentile(taken.latency_ms, 0.99), "ms");
    }
    (void)wall;
    dds_delete(pp);
  }

  // ---- the case study: robots in the process, and in three driver processes
  {
    for (const auto& r : robots) {
      if (!drivers.running(r)) drivers.start(r);
    }
    std::vector<double> local, remote;
    for (int i = 0; i < runs; ++i) {
      session::RunOptions o;
      o.threads = 2;
      auto t0 = Clock::now();
      auto a = session::run(*scenario, o);
      local.push_back(mrs::bench::seconds_since(t0));
      dds::CycloneOptions c;
      c.domain = drivers.domain();
      std::map<std::string, std::vector<std::string>> names;
      for (const auto& r : robots) names[r] = dds::joint_names(*scenario->robot_models.at(r));
      auto link = dds::make_session_link(c, robots, names);
      if (!link) return 1;
      session::RunOptions d;
      d.threads = 2;
      d.drivers = *link;
      d.remote_robots = {robots.begin(), robots.end()};
      t0 = Clock::now();
      auto b = session::run(*scenario, d);
      remote.push_back(mrs::bench::seconds_since(t0));
      if (!a || !b || session::exit_code(*a) != 0 || session::exit_code(*b) != 0) {
        fmt::print(stderr, "a case-study run failed\n");
        return 1;
      }
    }
    const double l = percentile(local, 0.5), r = percentile(remote, 0.5);
    result("casestudy_wall_s_inproc", l, "s");
    result("casestudy_wall_s_dds", r, "s");
    result("casestudy_dds_over_inproc", r / l, "x");
  }

  // ---- a driver killed, and started again: until the session's link says so
  {
    dds::CycloneOptions c;
    c.domain = drivers.domain();
    auto link = dds::make_session_link(c, {"robot_3"});
    if (!link || !(*link)->wait_for({"robot_3"}, std::chrono::seconds(30)).empty()) return 1;
    std::mutex mu;
    std::condition_variable cv;
    std::optional<bool> alive;
    (*link)->attach("robot_3", dds::SessionLink::Handlers{[](sim::DriveReport) {},
                                                          [&](bool a, const std::string&) {
                                                            std::lock_guard lock(mu);
                                                            alive = a;
                                                            cv.notify_all();
                                                          }});
    auto wait_for = [&](bool want) {
      const auto t0 = Clock::now();
      std::unique_lock lock(mu);
      cv.wait_for(lock, std::chrono::seconds(30), [&] { return alive == want; });
      return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    };
    drivers.kill("robot_3");
    result("driver_killed_to_gone_ms", wait_for(false), "ms");
    result("driver_lease_ms", static_cast<double>(c.lease.count()), "ms");
    drivers.start("robot_3");
    result("driver_started_to_back_ms", wait_for(true), "ms");
  }
  return 0;
}
