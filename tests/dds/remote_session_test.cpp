// The session with robots whose drivers run elsewhere (docs/dds.md), over the in-memory
// transport: the proxies and the drivers are actors on the session's runtime, so the
// deterministic runtime replays them. The DDS transport between processes is tested in
// tests/dds/processes_test.cpp.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "mrs/dds/memory_link.hpp"
#include "mrs/session/protocol.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "same_run.hpp"
#include "support/case_study_operator.hpp"

namespace mrs::session {
namespace {

using mrs::testing::case_study;

const std::set<std::string> kAll = {"robot_1", "robot_2", "robot_3"};

RunResult run_case_study(std::uint64_t seed, bool threads, const std::set<std::string>& remote,
                         std::shared_ptr<dds::MemoryBus> bus = nullptr, RunOptions o = {}) {
  o.deterministic = !threads;
  o.seed = seed;
  o.remote_robots = remote;
  if (!remote.empty()) o.memory_drivers = bus ? bus : dds::MemoryBus::make();
  auto r = run(case_study(), o);
  EXPECT_TRUE(r) << r.error().message;
  return r ? std::move(*r) : RunResult{};
}

void expect_same(const RunResult& a, const RunResult& b, const std::string& where) {
  mrs::testing::expect_same_run(a, b, where);
}

TEST(RemoteSessionTest, TheCaseStudyWithEveryRobotDrivenRemotelyIsTheInProcessRun) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const bool threads = seed == 3;
    const auto where = threads ? std::string("threads") : "seed " + std::to_string(seed);
    const auto local = run_case_study(seed, threads, {});
    auto bus = dds::MemoryBus::make();
    const auto remote = run_case_study(seed, threads, kAll, bus);
    EXPECT_EQ(exit_code(local), 0) << where << "\n" << summary_text(local);
    expect_same(local, remote, where);
    // The drivers moved the robots: every executed step went to a driver and was reported.
    std::size_t executed = 0;
    for (const auto& t : remote.tasks) executed += t.execution ? t.execution->steps.size() : 0;
    const auto n = bus->counts();
    EXPECT_EQ(n.steps, executed) << where;
    EXPECT_GT(n.reports, 10 * executed) << where;  // 100 Hz of simulated time while moving
    EXPECT_GT(n.clocks, 0u) << where;
    EXPECT_EQ(remote.remote_robots, (std::vector<std::string>(kAll.begin(), kAll.end())));
    EXPECT_NE(summary_text(remote).find("robots robot_1, robot_2, robot_3 driven by their drivers "
                                        "over memory"),
              std::string::npos);
    EXPECT_EQ(report_json(remote)["drivers_over"], "memory");
  }
}

TEST(RemoteSessionTest, APhysicsStepThatDoesNotDivideTheScriptsTimesChangesNothing) {
  // 3 ms: an operator's event at 5.0005 s, while the robots move, falls between two physics
  // steps, and the world steps past it as it does with no driver (it once waited there).
  const auto s = mrs::testing::case_study_with([](config::Scenario& c) {
    c.step_s = 0.003;
    // And an operator's event while the robots move (a select of the pallet deduces nothing).
    config::ScriptEvent select;
    select.time_s = 5.0005;
    select.operator_id = "operator_1";
    select.kind = core::PhysicalEvent::Kind::kSelect;
    select.object = "pallet";
    const auto at = std::find_if(c.script.begin(), c.script.end(),
                                 [](const config::ScriptEvent& e) { return e.time_s > 5.0005; });
    c.script.insert(at, select);
  });
  for (const bool threads : {false, true}) {
    RunOptions a, b;
    a.deterministic = b.deterministic = !threads;
    a.seed = b.seed = 1;
    b.remote_robots = kAll;
    b.memory_drivers = dds::MemoryBus::make();
    const auto local = run(s, a);
    const auto remote = run(s, b);
    ASSERT_TRUE(local && remote);
    expect_same(*local, *remote, threads ? "3 ms steps, threads" : "3 ms steps");
  }
}

TEST(RemoteSessionTest, OneRemoteRobotAmongLocalOnesChangesNothing) {
  const auto local = run_case_study(2, false, {});
  const auto mixed = run_case_study(2, false, {"robot_2"});
  expect_same(local, mixed, "robot_2 remote");
}

/// The ordinal (1, 2, ...) among `robot`'s steps, in the order they started, of its step that
/// grasps `object` in run `r`; 0 if none.
std::uint64_t grasp_ordinal(const RunResult& r, const std::string& robot,
                            const std::string& object) {
  std::vector<std::pair<double, bool>> steps;  // (start, is the grasp)
  for (const auto& t : r.tasks) {
    if (!t.execution) continue;
    for (const auto& e : t.execution->steps) {
      if (e.robot != robot) continue;
      const auto p = std::find_if(t.plan.steps.begin(), t.plan.steps.end(),
                                  [&](const planner::PlanStep& s) { return s.id == e.id; });
      const bool grasp = p != t.plan.steps.end() &&
                         p->primitive.kind == planner::StepKind::kGrasp &&
                         p->primitive.object == object;
      steps.emplace_back(e.outcome.start_s, grasp);
    }
  }
  std::stable_sort(steps.begin(), steps.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].second) return i + 1;
  }
  return 0;
}

TEST(RemoteSessionTest, ADriverThatDiesWhileItCarriesAPartMakesItsRobotUnavailable) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto where = "seed " + std::to_string(seed);
    const auto local = run_case_study(seed, false, {});
    const auto grasp = grasp_ordinal(local, "robot_2", "metal_part_1");
    ASSERT_GT(grasp, 0u) << where;
    auto bus = dds::MemoryBus::make();
    bus->kill_during("robot_2", grasp + 1, 0.05);  // the move after the grasp: it carries it
    std::vector<nlohmann::json> told;
    RunOptions o;
    o.output = [&](const nlohmann::json& j) {
      if (j.value("type", "") == "driver") told.push_back(j);
    };
    const auto r = run_case_study(seed, false, kAll, bus, o);
    // The carry failed, naming robot_2, within the step it died in.
    const sim::ExecutionReport::Step* failed = nullptr;
    for (const auto& t : r.tasks) {
      if (!t.execution) continue;
      for (const auto& e : t.execution->steps) {
        if (!e.outcome.ok && !failed) failed = &e;
      }
    }
    ASSERT_NE(failed, nullptr) << where << "\n" << summary_text(r);
    EXPECT_EQ(failed->robot, "robot_2") << where;
    EXPECT_NE(failed->outcome.reason.find("robot_2 became unavailable"), std::string::npos)
        << failed->outcome.reason;
    ASSERT_EQ(told.size(), 1u) << where;
    EXPECT_EQ(told[0]["robot"], "robot_2");
    EXPECT_EQ(told[0]["alive"], false);
    // Nothing is left unaccounted: the task was repaired or waits for the operator, who is
    // told which robot.
    const auto b = balance(r);
    EXPECT_EQ(b.tasks_unaccounted, 0) << where;
    EXPECT_EQ(b.events_unaccounted, 0) << where;
    ASSERT_EQ(r.requests.size(), 1u) << where << "\n" << summary_text(r);
    EXPECT_NE(r.requests[0].message.find("robot_2 is marked unavailable"), std::string::npos)
        << r.requests[0].message;
    EXPECT_EQ(b.tasks_needing_operator, 1u) << where;
  }
}

/// A live operator who brings both parts to the welding location, and when the session has
/// asked for help (robot_2's driver died), restarts robot_2's driver and answers "retry"; then
/// puts the composite on the pallet.
class RestartingOperator final : public OperatorSource {
 public:
  explicit RestartingOperator(std::shared_ptr<dds::MemoryBus> bus) : bus_(std::move(bus)) {}
  void heard(const nlohmann::json& j) {
    const auto type = j.value("type", "");
    if (type == "driver") drivers.push_back(j);
    if (type == "request_opened") request_ = j["request"].value("id", 0);
    if (type == "execution" && j.value("task", 0) == 1 && j.value("ok", false)) welded_ = true;
  }
  std::optional<Item> next() override {
    std::string line;
    if (step_ < mrs::testing::parts_to_welding_location().size()) {
      line = mrs::testing::parts_to_welding_location()[step_++];
    } else if (request_ != 0 && !restarted_) {
      bus_->set_alive("robot_2", true);  // the driver process is started again
      restarted_ = true;
      line = R"({"type":"state"})";
    } else if (restarted_ && !retried_) {
      retried_ = true;
      line = fmt::format(R"({{"type":"retry","request":{}}})", request_);
    } else if (welded_ && pallet_ < mrs::testing::composite_to_pallet().size()) {
      line = mrs::testing::composite_to_pallet()[pallet_++];
    } else {
      return std::nullopt;
    }
    return mrs::testing::operator_item(line, ++lines_);
  }
  std::vector<nlohmann::json> drivers;

 private:
  std::shared_ptr<dds::MemoryBus> bus_;
  std::size_t step_ = 0, pallet_ = 0;
  std::uint64_t lines_ = 0, request_ = 0;
  bool restarted_ = false, retried_ = false, welded_ = false;
};

TEST(RemoteSessionTest, ARestartedDriverMakesItsRobotAvailableAgainAndTheTaskCompletes) {
  const auto grasp = grasp_ordinal(run_case_study(1, false, {}), "robot_2", "metal_part_1");
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const auto where = "seed " + std::to_string(seed);
    auto bus = dds::MemoryBus::make();
    bus->kill_during("robot_2", grasp + 1, 0.05);
    RestartingOperator op(bus);
    RunOptions o;
    o.live = &op;
    o.output = [&](const nlohmann::json& j) { op.heard(j); };
    const auto r = run_case_study(seed, false, kAll, bus, o);
    ASSERT_EQ(op.drivers.size(), 2u) << where;
    EXPECT_EQ(op.drivers[0]["alive"], false);
    EXPECT_EQ(op.drivers[1]["alive"], true);
    EXPECT_EQ(op.drivers[1]["robot"], "robot_2");
    ASSERT_EQ(r.requests.size(), 1u) << where;
    EXPECT_EQ(r.requests[0].closed_by, "retry by operator_1") << where;
    // robot_2 finished carrying metal_part_1 after its driver came back.
    bool carried_after = false;
    for (const auto& t : r.tasks) {
      if (t.attempt < 2 || !t.execution) continue;
      for (const auto& e : t.execution->steps)
        carried_after |= e.robot == "robot_2" && e.outcome.ok;
    }
    EXPECT_TRUE(carried_after) << where << "\n" << summary_text(r);
    const auto b = balance(r);
    EXPECT_EQ(b.tasks_done, 2u) << where << "\n" << summary_text(r);
    EXPECT_EQ(b.tasks_unaccounted, 0) << where;
    EXPECT_EQ(exit_code(r), 0) << where;
  }
}

}  // namespace
}  // namespace mrs::session
