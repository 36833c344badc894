// The release path of the case study, pinned as a message trace: every delivery (sender ->
// receiver: message type) from the operator's release of metal_part_2 to the plan's arrival at
// the simulation (which starts its first primitives in that handler), and the deliveries per
// executed step of the weld, on the deterministic runtime. A change that adds or removes a hop
// shows here as a one-line diff, and in docs/architecture.md section 2, whose copy of the trace
// this test checks.
//
// Time advances (the simulation's own Advance, the script's RunUntil) are not counted: they
// are the clock, not control.
//
// After a change to the path (say why in the commit), rewrite the docs' copy with
// MRS_WRITE_DOCS=1 build/bin/mrs_tests --gtest_filter='ReleasePathTest.*'

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "mrs/session/session.hpp"
#include "support/case_study.hpp"
#include "support/trace.hpp"

namespace mrs::session {
namespace {

struct Trace {
  std::vector<std::string> lines;  // "sender -> receiver: Type", in delivery order
  RunResult result;
};

Trace case_study_trace() {
  spdlog::set_level(spdlog::level::warn);
  RunOptions o;
  o.deterministic = true;
  testing::DeliveryLog log("script");
  o.on_delivery = log.hook();
  auto r = run(testing::case_study(), o);
  EXPECT_TRUE(r) << r.error().message;
  if (!r) return {};
  auto lines = log.lines(r->metrics);
  return {std::move(lines), std::move(*r)};
}

bool is_time(const std::string& line) {
  return line.ends_with(": Advance") || line.ends_with(": RunUntil") ||
         line.ends_with(": start (system)");
}

bool ends_with_type(const std::string& line, const std::string& type) {
  return line.ends_with(": " + type);
}

/// From the delivery of the release of metal_part_2 (the script's 6th operator event) to the
/// plan's ExecutePlan, time advances left out.
std::vector<std::string> release_path(const Trace& t, std::size_t& end) {
  std::size_t events = 0, start = 0;
  for (std::size_t i = 0; i < t.lines.size(); ++i) {
    if (ends_with_type(t.lines[i], "FromOperator") && ++events == 6) {
      start = i;
      break;
    }
  }
  std::vector<std::string> out;
  for (end = start; end < t.lines.size(); ++end) {
    if (is_time(t.lines[end])) continue;
    out.push_back(t.lines[end]);
    if (ends_with_type(t.lines[end], "ExecutePlan")) break;
  }
  return out;
}

/// The deliveries of the weld's execution (after its ExecutePlan, to its last StepDone to the
/// session), time advances left out, counted by line.
std::map<std::string, int> execution(const Trace& t, std::size_t execute, int& total) {
  std::size_t last = execute;
  for (std::size_t i = execute + 1; i < t.lines.size(); ++i) {
    if (ends_with_type(t.lines[i], "FromOperator")) break;  // the pallet drag: task 2
    if (t.lines[i] == "simulation -> session: StepDone") last = i;
  }
  std::map<std::string, int> out;
  total = 0;
  for (std::size_t i = execute + 1; i <= last; ++i) {
    if (is_time(t.lines[i])) continue;
    ++out[t.lines[i]];
    ++total;
  }
  return out;
}

std::string docs_block(const std::vector<std::string>& path, const std::map<std::string, int>& exec,
                       int total, std::size_t steps) {
  std::ostringstream o;
  o << "```text\n";
  for (std::size_t i = 0; i < path.size(); ++i) o << fmt::format("{:2}  {}\n", i + 1, path[i]);
  o << "```\n\n"
    << fmt::format(
           "{} deliveries from the release to the plan's arrival at the simulation, which starts "
           "its first primitives. The weld's execution: {} "
           "deliveries for {} steps ({:.1f} per step):\n\n",
           path.size(), total, steps, static_cast<double>(total) / static_cast<double>(steps))
    << "```text\n";
  for (const auto& [line, n] : exec) o << fmt::format("{:3}  {}\n", n, line);
  o << "```\n";
  return o.str();
}

/// What each actor on the path does of its own (none only passes messages on).
const std::map<std::string, std::string>& jobs() {
  static const std::map<std::string, std::string> j = {
      {"script", "the operator's script: the release of metal_part_2"},
      {"session", "the policy: tasks, plans, executions and requests"},
      {"user_action_detector", "turns the physical event into a user action (task nets)"},
      {"messenger", "the blackboard: keeps the actions until the task manager asks"},
      {"task_manager", "matches actions against the task nets' transitions"},
      {"task_interpreter", "binds the fired net to a task description"},
      {"simulation", "the physics, the schedule of the plans, and simulated time"},
      {"action_controller", "checks a task can be planned, keeps the usage log"},
      {"action_dispatcher", "chooses the action pattern by the dispatch rules"},
      {"planner:weld_objects", "solves the pattern's constraint net"},
  };
  return j;
}

void expect_every_actor_has_a_job(const std::vector<std::string>& lines) {
  for (const auto& line : lines) {
    const auto arrow = line.find(" -> ");
    const auto colon = line.find(": ", arrow);
    for (const auto& who : {line.substr(0, arrow), line.substr(arrow + 4, colon - arrow - 4)}) {
      EXPECT_TRUE(jobs().count(who)) << who << " is on the path with no job of its own: " << line;
    }
  }
}

TEST(ReleasePathTest, TheReleaseOfMetalPart2IsThisTrace) {
  const auto t = case_study_trace();
  std::size_t execute = 0;
  const auto path = release_path(t, execute);
  const std::vector<std::string> pinned = {
      "script -> session: FromOperator",
      "session -> user_action_detector: PhysicalEvent",
      "user_action_detector -> messenger: Put",
      "messenger -> task_manager: Batch",
      "task_manager -> messenger: Demand",
      "task_manager -> task_interpreter: InterpretBatch",
      // Where the part now is in its task net, for the operators' pages (object_state).
      "task_interpreter -> session: ObjectTaskState",
      "task_interpreter -> session: TaskDescription",
      "session -> simulation: Describe",
      "simulation -> session: reply (system)",
      "session -> action_controller: PlanTask",
      "action_controller -> action_dispatcher: Dispatch",
      "action_dispatcher -> planner:weld_objects: PlanPattern",
      "planner:weld_objects -> action_controller: Planned",
      "action_controller -> session: PlanReady",
      "session -> simulation: ExecutePlan",
  };
  EXPECT_EQ(path, pinned);
  EXPECT_LE(path.size(), 16u);
  expect_every_actor_has_a_job(path);

  int total = 0;
  const auto exec = execution(t, execute, total);
  const std::size_t steps = t.result.tasks.empty() ? 0 : t.result.tasks[0].plan.steps.size();
  EXPECT_EQ(steps, 34u);
  // One progress report per step; nothing else moves while the plan runs.
  const std::map<std::string, int> pinned_exec = {
      {"simulation -> session: StepDone", 34},
  };
  EXPECT_EQ(total, 34);  // 1 per step
  EXPECT_LE(total, static_cast<int>(2 * steps));
  EXPECT_EQ(exec, pinned_exec);
  std::vector<std::string> exec_lines;
  for (const auto& [line, n] : exec) exec_lines.push_back(line);
  expect_every_actor_has_a_job(exec_lines);

  // docs/architecture.md carries this trace, generated here.
  const std::string path_md = std::string(MRS_SOURCE_DIR) + "/docs/architecture.md";
  std::ifstream in(path_md);
  std::string doc{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string open = "<!-- release-path: written by ReleasePathTest -->\n";
  const std::string close = "<!-- /release-path -->";
  const auto a = doc.find(open), b = doc.find(close);
  ASSERT_NE(a, std::string::npos) << path_md << " has no " << open;
  ASSERT_NE(b, std::string::npos) << path_md << " has no " << close;
  const std::string block = docs_block(path, exec, total, steps);
  if (const char* w = std::getenv("MRS_WRITE_DOCS"); w != nullptr && std::string(w) == "1") {
    doc.replace(a + open.size(), b - a - open.size(), block);
    std::ofstream(path_md) << doc;
  }
  EXPECT_EQ(doc.substr(a + open.size(), b - a - open.size()), block)
      << path_md << "'s copy of the trace is not the trace (MRS_WRITE_DOCS=1 rewrites it)";
}

}  // namespace
}  // namespace mrs::session
