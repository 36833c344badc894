// Robots driven by `mrs robot` processes over Cyclone DDS (docs/dds.md): the case study with
// each robot's driver in a process of its own gives the in-process run; a driver killed while
// its robot carries a part makes the robot unavailable, and started again makes it available.
//
// Nothing leaves the machine: every process reads the project's loopback configuration
// (config/dds/loopback.xml) and the test takes a DDS domain of its own, one whose discovery
// port is free. Each driver is stopped (or killed) by the test before it ends.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>

#include <dds/dds.h>

#include "cli.hpp"
#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/session/protocol.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "over_dds.hpp"
#include "processes.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "same_run.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"
#include "support/case_study_operator.hpp"

namespace mrs::session {
namespace {

using mrs::testing::DriverProcesses;

using mrs::testing::case_study;

const auto& kRobots = mrs::testing::kCaseStudyRobots;
constexpr int kLeaseMs = mrs::testing::kProcessLeaseMs;
const std::vector<std::string> kDriverArgs = {"--lease-ms", std::to_string(kLeaseMs)};

using mrs::testing::over_dds;

TEST(DdsProcessesTest, TheCaseStudyWithThreeDriverProcessesIsTheInProcessRun) {
  DriverProcesses drivers(case_study().file, kDriverArgs);
  for (const auto& r : kRobots) drivers.start(r);
  RunOptions local;
  local.threads = 2;
  const auto in_process = run(case_study(), local);
  ASSERT_TRUE(in_process) << in_process.error().message;
  const auto remote = run(case_study(), over_dds(drivers.domain()));
  ASSERT_TRUE(remote) << remote.error().message;
  EXPECT_EQ(exit_code(*remote), 0) << summary_text(*remote);
  mrs::testing::expect_same_run(*in_process, *remote, "three driver processes");
  // The drivers stay for the next session, which starts on its own clock.
  const auto again = run(case_study(), over_dds(drivers.domain()));
  ASSERT_TRUE(again) << again.error().message;
  mrs::testing::expect_same_run(*in_process, *again, "the next session");
  for (const auto& r : kRobots) EXPECT_TRUE(drivers.running(r)) << r;
}

/// The operator of the case study, live: both parts to the welding location; then, if the
/// session asks for help, "retry" once robot_2's driver is back; once the weld is done, the
/// composite to the pallet. Waits are bounded: a session that never welds ends the input.
class Operator final : public OperatorSource {
 public:
  void heard(const nlohmann::json& j) {
    std::lock_guard lock(mu_);
    const auto type = j.value("type", "");
    if (type == "driver") drivers.push_back(j);
    if (type == "request_opened") request_ = j["request"].value("id", 0);
    if (type == "execution" && j.value("task", 0) == 1 && j.value("ok", false)) welded_ = true;
    if (type == "step") steps.push_back(j);
    if (on_message) on_message(j);
    cv_.notify_all();
  }
  std::optional<Item> next() override {
    std::unique_lock lock(mu_);
    std::string line;
    const auto bound = std::chrono::seconds(60);
    if (step_ < mrs::testing::parts_to_welding_location().size()) {
      line = mrs::testing::parts_to_welding_location()[step_++];
    } else if (!retried_ && !welded_) {
      // Either the session repaired the weld (robot_2's driver was back in time) and it is
      // done, or it asks for help: then, once robot_2 is back, "retry".
      const auto back = [&] { return drivers.size() >= 2 && drivers.back().value("alive", false); };
      if (!cv_.wait_for(lock, bound, [&] { return welded_ || (request_ != 0 && back()); }))
        return std::nullopt;
      if (welded_) return next_locked();
      retried_ = true;
      line = R"({"type":"retry","request":)" + std::to_string(request_) + "}";
    } else {
      if (!cv_.wait_for(lock, bound, [&] { return welded_; })) return std::nullopt;
      return next_locked();
    }
    return item_of(line);
  }
  std::function<void(const nlohmann::json&)> on_message;  // on the session's threads
  std::vector<nlohmann::json> drivers, steps;

 private:
  // The composite to the pallet, once the weld is done.
  std::optional<Item> next_locked() {
    if (pallet_ >= mrs::testing::composite_to_pallet().size()) return std::nullopt;
    return item_of(mrs::testing::composite_to_pallet()[pallet_++]);
  }
  std::optional<Item> item_of(const std::string& line) {
    return mrs::testing::operator_item(line, ++lines_);
  }
  std::mutex mu_;
  std::condition_variable cv_;
  std::size_t step_ = 0, pallet_ = 0;
  std::uint64_t lines_ = 0, request_ = 0;
  bool retried_ = false, welded_ = false;
};

/// The id of `robot`'s step that follows its grasp of `object` (it holds it then), in run `r`.
std::string after_grasp(const RunResult& r, const std::string& robot, const std::string& object) {
  for (const auto& t : r.tasks) {
    if (!t.execution) continue;
    std::vector<sim::ExecutionReport::Step> mine;
    for (const auto& e : t.execution->steps) {
      if (e.robot == robot) mine.push_back(e);
    }
    std::stable_sort(mine.begin(), mine.end(), [](const auto& a, const auto& b) {
      return a.outcome.start_s < b.outcome.start_s;
    });
    for (std::size_t i = 0; i + 1 < mine.size(); ++i) {
      for (const auto& s : t.plan.steps) {
        if (s.id == mine[i].id && s.primitive.kind == planner::StepKind::kGrasp &&
            s.primitive.object == object)
          return mine[i + 1].id;
      }
    }
  }
  return "";
}

TEST(DdsProcessesTest, ADriverKilledWhileItCarriesAPartAndStartedAgain) {
  RunOptions local;
  local.threads = 2;
  const auto in_process = run(case_study(), local);
  ASSERT_TRUE(in_process) << in_process.error().message;
  // robot_2 grasps metal_part_1, lifts it, and waits until the obstacle is out of the way
  // before it carries it to the welding location.
  const auto lifted = after_grasp(*in_process, "robot_2", "metal_part_1");
  ASSERT_FALSE(lifted.empty());

  DriverProcesses drivers(case_study().file, kDriverArgs);
  for (const auto& r : kRobots) drivers.start(r);
  Operator op;
  std::atomic<bool> killed{false}, restarted{false};
  op.on_message = [&](const nlohmann::json& j) {
    // robot_2 has lifted metal_part_1; the carry comes next: its driver is killed.
    if (j.value("type", "") == "step" && j.value("step", "") == lifted && j.value("ok", false) &&
        !killed.exchange(true))
      drivers.kill("robot_2");
    // The session has seen it gone: it is started again.
    if (j.value("type", "") == "driver" && !j.value("alive", true) && !restarted.exchange(true))
      drivers.start("robot_2");
  };
  auto o = over_dds(drivers.domain());
  o.live = &op;
  o.output = [&](const nlohmann::json& j) { op.heard(j); };
  const auto r = run(case_study(), o);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_TRUE(killed.load());
  ASSERT_GE(op.drivers.size(), 2u) << summary_text(*r);
  EXPECT_EQ(op.drivers[0]["robot"], "robot_2");
  EXPECT_EQ(op.drivers[0]["alive"], false);
  EXPECT_NE(op.drivers[0].value("reason", "").find("liveliness lapsed"), std::string::npos)
      << op.drivers[0].dump();
  EXPECT_EQ(op.drivers[1]["alive"], true);
  // The step under way failed naming robot_2; the session asked the operator, naming it.
  bool failed = false;
  for (const auto& s : op.steps) {
    failed |= s.value("robot", "") == "robot_2" && !s.value("ok", true) &&
              s.value("reason", "").find("robot_2 became unavailable") != std::string::npos;
  }
  EXPECT_TRUE(failed) << summary_text(*r);
  // The weld task was repaired with robot_2 back, or the operator was asked, naming robot_2,
  // and answered once it was back.
  ASSERT_LE(r->requests.size(), 1u) << summary_text(*r);
  if (!r->requests.empty()) {
    EXPECT_NE(r->requests[0].message.find("robot_2"), std::string::npos) << r->requests[0].message;
    EXPECT_EQ(r->requests[0].closed_by, "retry by operator_1");
  }
  // robot_2 carried the part on after its driver was back: both tasks done, nothing lost.
  bool carried = false;
  for (const auto& t : r->tasks) {
    if (t.attempt < 2 || !t.execution) continue;
    for (const auto& e : t.execution->steps) carried |= e.robot == "robot_2" && e.outcome.ok;
  }
  EXPECT_TRUE(carried) << summary_text(*r);
  const auto b = balance(*r);
  EXPECT_EQ(b.tasks_done, 2u) << summary_text(*r);
  EXPECT_EQ(b.tasks_unaccounted, 0);
  EXPECT_EQ(b.events_unaccounted, 0);
  EXPECT_EQ(exit_code(*r), 0) << summary_text(*r);
}

TEST(DdsProcessesTest, ASessionSaysWhichDriversAreMissingAndWhichRobotsDoNotExist) {
  DriverProcesses drivers(case_study().file, kDriverArgs);  // the domain and loopback
  drivers.start("robot_1");
  const auto scenario = mrs::testing::shell_quoted(case_study().file);
  const auto domain = std::to_string(drivers.domain());
  const auto missing =
      mrs::testing::run_mrs("run " + scenario + " --robots dds --domain " + domain +
                            " --lease-ms " + std::to_string(kLeaseMs) + " --driver-wait 2 -q");
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  EXPECT_NE(missing.out.find("no driver for robot_2, robot_3 within 2 s"), std::string::npos)
      << missing.out;
  EXPECT_NE(missing.out.find("mrs robot"), std::string::npos) << missing.out;
  const auto unknown =
      mrs::testing::run_mrs("run " + scenario + " --robots dds:robot_9 --domain " + domain);
  EXPECT_EQ(unknown.exit_code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("--robots names 'robot_9'"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("robot_1, robot_2, robot_3"), std::string::npos) << unknown.out;
  const auto driver = mrs::testing::run_mrs("robot " + scenario + " --robot robot_9");
  EXPECT_EQ(driver.exit_code, 2) << driver.out;
  EXPECT_NE(driver.out.find("has no robot 'robot_9'"), std::string::npos) << driver.out;
}

/// Takes one sample from `reader` within `seconds` (bounded waits on a waitset); calls `use` on
/// it and returns true, or false if none came.
template <typename Use>
bool take_one(dds_entity_t participant, dds_entity_t reader, int seconds, const Use& use) {
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t ready = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(waitset, ready, reader);
  bool got = false;
  for (int tries = 0; tries < seconds && !got; ++tries) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_SECS(1));
    void* samples[1] = {nullptr};
    dds_sample_info_t info[1];
    while (!got && dds_take(reader, samples, info, 1, 1) == 1) {
      if (info[0].valid_data) got = use(samples[0]);
      dds_return_loan(reader, samples, 1);
      samples[0] = nullptr;
    }
  }
  dds_delete(waitset);
  return got;
}

TEST(DdsProcessesTest, ADriverPublishesItsArmAtHomeFromItsStartUnderItsJointPrefix) {
  // No session at all: a ROS 2 listener sees the robot at once, with joints named apart.
  auto args = kDriverArgs;
  args.insert(args.end(), {"--joint-prefix", "{robot}_"});
  DriverProcesses drivers(case_study().file, args);
  const auto domain = drivers.domain();  // also points this process at the loopback config
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  ASSERT_GT(participant, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t topic = dds_create_topic(participant, &sensor_msgs_msg_dds__JointState__desc,
                                              "rt/robot_2/joint_states", qos, nullptr);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(reader, 0);
  ASSERT_TRUE(drivers.start("robot_2"));
  std::vector<std::string> names;
  std::vector<double> positions;
  double stamp = -1;
  // Bounded: the driver's start and discovery on loopback take well under a second.
  take_one(participant, reader, 60, [&](const void* sample) {
    const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(sample);
    for (std::uint32_t k = 0; k < m->name._length; ++k) names.emplace_back(m->name._buffer[k]);
    positions.assign(m->position._buffer, m->position._buffer + m->position._length);
    stamp = m->header.stamp.sec + m->header.stamp.nanosec * 1e-9;
    return true;
  });
  // The robot's URDF, read late (transient local), names its joints under the same prefix.
  dds_qos_t* latched = dds_create_qos();
  dds_qset_reliability(latched, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(latched, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(latched, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t description =
      dds_create_reader(participant,
                        dds_create_topic(participant, &std_msgs_msg_dds__String__desc,
                                         "rt/robot_2/robot_description", latched, nullptr),
                        latched, nullptr);
  dds_delete_qos(latched);
  std::string urdf;
  take_one(participant, description, 30, [&](const void* sample) {
    urdf = static_cast<const std_msgs_msg_dds__String_*>(sample)->data;
    return true;
  });
  dds_delete(participant);
  const auto& model = *case_study().robot_models.at("robot_2");
  auto described = sim::RobotModel::parse(urdf, "robot_description");
  ASSERT_TRUE(described) << described.error().to_string();
  EXPECT_EQ(dds::joint_names(*described), names);
  ASSERT_EQ(names, dds::joint_names(model, "robot_2_"));
  EXPECT_EQ(names.front().rfind("robot_2_", 0), 0u);
  const Eigen::VectorXd& home = case_study().home.at("robot_2");
  ASSERT_EQ(positions.size(), static_cast<std::size_t>(home.size()));
  for (std::size_t k = 0; k < positions.size(); ++k)
    EXPECT_DOUBLE_EQ(positions[k], home[static_cast<Eigen::Index>(k)]) << names[k];
  EXPECT_DOUBLE_EQ(stamp, 0.0);
}

TEST(DdsProcessesTest, ADriverIsARos2NodeWithItsTopics) {
  DriverProcesses drivers(case_study().file, kDriverArgs);
  const auto domain = drivers.domain();
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  ASSERT_GT(participant, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t info_reader = dds_create_reader(
      participant,
      dds_create_topic(participant, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                       "ros_discovery_info", qos, nullptr),
      qos, nullptr);
  dds_delete_qos(qos);
  const dds_entity_t publications =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  ASSERT_GT(info_reader, 0);
  ASSERT_GT(publications, 0);
  ASSERT_TRUE(drivers.start("robot_2"));
  std::string ns, name;
  std::vector<std::vector<std::uint8_t>> writers, readers;
  const bool announced = take_one(participant, info_reader, 30, [&](const void* sample) {
    const auto* m = static_cast<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(sample);
    if (m->node_entities_info_seq._length != 1) return false;
    const auto& n = m->node_entities_info_seq._buffer[0];
    ns = n.node_namespace;
    name = n.node_name;
    for (std::uint32_t k = 0; k < n.writer_gid_seq._length; ++k)
      writers.emplace_back(n.writer_gid_seq._buffer[k].data, n.writer_gid_seq._buffer[k].data + 24);
    for (std::uint32_t k = 0; k < n.reader_gid_seq._length; ++k)
      readers.emplace_back(n.reader_gid_seq._buffer[k].data, n.reader_gid_seq._buffer[k].data + 24);
    return true;
  });
  ASSERT_TRUE(announced) << "no ros_discovery_info within 30 s";
  EXPECT_EQ(ns, "/");
  EXPECT_EQ(name, "robot_2_driver");
  EXPECT_EQ(writers.size(), 2u);  // the joint states and the robot description
  EXPECT_EQ(readers.size(), 1u);  // the clock
  // The writer it names is the joint-state writer, as DDS's own discovery tells it.
  std::vector<std::uint8_t> joint_states;
  take_one(participant, publications, 30, [&](const void* sample) {
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(sample);
    if (std::string(e->topic_name) != "rt/robot_2/joint_states") return false;
    joint_states.assign(e->key.v, e->key.v + 16);
    joint_states.resize(24, 0);
    return true;
  });
  dds_delete(participant);
  EXPECT_NE(std::find(writers.begin(), writers.end(), joint_states), writers.end());
}

}  // namespace
}  // namespace mrs::session
