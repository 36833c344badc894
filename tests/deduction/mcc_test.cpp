// Every model of the Model Checking Contest validation set gives exactly the numbers in its
// EXPECTED.tsv, through the same JSON the command line prints.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sys/wait.h>
#include <sstream>

#include "mrs/deduction/net_report.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "cli.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

const std::string kMcc = mrs::testing::shared_data() + "/mcc";

struct Expected {
  std::string model;
  std::uint64_t states, edges, max_in_place, max_per_marking;
  bool deadlock, quasi_live, live, one_safe;
};

std::vector<Expected> read_expected() {
  std::ifstream in(kMcc + "/EXPECTED.tsv");
  std::vector<Expected> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<std::string> f;
    for (std::string cell; std::getline(row, cell, '\t');) f.push_back(cell);
    if (f.size() < 14) continue;
    out.push_back({f[0], std::stoull(f[6]), std::stoull(f[7]), std::stoull(f[8]),
                   std::stoull(f[9]), f[10] == "TRUE", f[11] == "TRUE", f[12] == "TRUE",
                   f[13] == "TRUE"});
  }
  return out;
}

class MccTest : public ::testing::TestWithParam<Expected> {};

TEST_P(MccTest, ReachabilityMatchesTheContestAnswers) {
  const Expected& e = GetParam();
  auto net = read_pnml_file(kMcc + "/" + e.model + "/model.pnml");
  ASSERT_TRUE(net) << net.error().to_string();
  const auto j = reachability_json(*net, analyse_reachability(*net));
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["states"].get<std::uint64_t>(), e.states);
  EXPECT_EQ(j["edges"].get<std::uint64_t>(), e.edges);
  EXPECT_EQ(j["max_tokens_in_place"].get<std::uint64_t>(), e.max_in_place);
  EXPECT_EQ(j["max_tokens_per_marking"].get<std::uint64_t>(), e.max_per_marking);
  EXPECT_EQ(j["deadlock"].get<bool>(), e.deadlock);
  EXPECT_EQ(j["dead_transitions"].empty(), e.quasi_live);
  EXPECT_EQ(j["live"].get<bool>(), e.live);
  EXPECT_EQ(j["one_safe"].get<bool>(), e.one_safe);
}

INSTANTIATE_TEST_SUITE_P(Models, MccTest, ::testing::ValuesIn(read_expected()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.model;
                           for (auto& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

TEST(MccSetTest, AllTwentyModelsAreListed) {
  ASSERT_EQ(read_expected().size(), 20U)
      << "cannot read " << kMcc << "/EXPECTED.tsv: the shared data is expected at "
      << "../shared/data next to the source tree, or set MRS_SHARED_DATA";
}

TEST(ReachabilityTest, DeadlockWitnessIsAShortestFiringSequence) {
  auto net = read_pnml_file(kMcc + "/ResAllocation-PT-R002C002/model.pnml");
  ASSERT_TRUE(net);
  const auto r = analyse_reachability(*net);
  ASSERT_TRUE(r.deadlock);
  // Replaying the witness from the initial marking reaches a marking that enables nothing.
  Marking m = net->initial_marking();
  for (const auto t : r.deadlock_witness) {
    ASSERT_TRUE(net->enabled(m, t));
    m = net->fire(m, t);
  }
  EXPECT_EQ(m, r.deadlock_marking);
  for (std::uint32_t t = 0; t < net->transitions.size(); ++t) EXPECT_FALSE(net->enabled(m, t));
}

// Several threads give the very report one thread gives: states are numbered alike, so the
// witness is the same too. Every level is split, however small.
TEST(ReachabilityTest, ThreadsDoNotChangeTheAnswer) {
  for (const char* model : {"Philosophers-PT-000005", "IBM319-PT-none", "Peterson-PT-2",
                            "TokenRing-PT-005", "Dekker-PT-010", "SwimmingPool-PT-01"}) {
    auto net = read_pnml_file(kMcc + "/" + model + "/model.pnml");
    ASSERT_TRUE(net) << model;
    const auto one = analyse_reachability(*net);
    const auto three = analyse_reachability(*net, {.threads = 3, .min_parallel_level = 1});
    EXPECT_EQ(reachability_json(*net, one), reachability_json(*net, three)) << model;
    EXPECT_EQ(one.place_bounds, three.place_bounds) << model;
    EXPECT_EQ(one.deadlock_marking, three.deadlock_marking) << model;
    const auto limited = analyse_reachability(*net, {.max_states = 1000, .threads = 2,
                                                     .min_parallel_level = 1});
    const auto limited_one = analyse_reachability(*net, {.max_states = 1000});
    EXPECT_EQ(reachability_json(*net, limited), reachability_json(*net, limited_one)) << model;
  }
}

TEST(ReachabilityTest, StateLimitSaysTheReportIsIncomplete) {
  auto net = read_pnml_file(kMcc + "/SwimmingPool-PT-01/model.pnml");
  ASSERT_TRUE(net);
  const auto r = analyse_reachability(*net, {.max_states = 1000});
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.states, 1000U);
  EXPECT_NE(reachability_text(*net, r).find("INCOMPLETE"), std::string::npos);
}

// Liveness when the graph is not one strongly connected component (the search over terminal
// components) and when it is (the search back to the initial marking).
TEST(ReachabilityTest, LivenessLooksAtEveryTerminalComponent) {
  // A token in `start` goes left or right and then loops there for ever: two terminal
  // components, each with one transition, no deadlock, every transition fires.
  PtNet net;
  const auto start = net.add_place("start", 1);
  const auto left = net.add_place("left");
  const auto right = net.add_place("right");
  const auto go_left = net.add_transition("go_left");
  net.add_input(go_left, start);
  net.add_output(go_left, left);
  const auto go_right = net.add_transition("go_right");
  net.add_input(go_right, start);
  net.add_output(go_right, right);
  const auto loop_left = net.add_transition("loop_left");
  net.add_input(loop_left, left);
  net.add_output(loop_left, left);
  const auto loop_right = net.add_transition("loop_right");
  net.add_input(loop_right, right);
  net.add_output(loop_right, right);
  const auto r = analyse_reachability(net);
  EXPECT_EQ(r.states, 3U);
  EXPECT_EQ(r.edges, 4U);
  EXPECT_FALSE(r.deadlock);
  EXPECT_TRUE(r.quasi_live);
  EXPECT_FALSE(r.live);
  EXPECT_EQ(r.terminal_sccs, 2U);

  // Both ways lead back to the start: one component holding every transition.
  PtNet ring;
  const auto a = ring.add_place("a", 1);
  const auto b = ring.add_place("b");
  const auto c = ring.add_place("c");
  const auto ab = ring.add_transition("ab");
  ring.add_input(ab, a);
  ring.add_output(ab, b);
  const auto ac = ring.add_transition("ac");
  ring.add_input(ac, a);
  ring.add_output(ac, c);
  const auto ba = ring.add_transition("ba");
  ring.add_input(ba, b);
  ring.add_output(ba, a);
  const auto ca = ring.add_transition("ca");
  ring.add_input(ca, c);
  ring.add_output(ca, a);
  const auto live = analyse_reachability(ring);
  EXPECT_TRUE(live.live);
  EXPECT_EQ(live.terminal_sccs, 1U);

  // A first step that never comes back: the one terminal component lacks it.
  PtNet prefix;
  const auto p0 = prefix.add_place("p0", 1);
  const auto p1 = prefix.add_place("p1");
  const auto p2 = prefix.add_place("p2");
  const auto enter = prefix.add_transition("enter");
  prefix.add_input(enter, p0);
  prefix.add_output(enter, p1);
  const auto there = prefix.add_transition("there");
  prefix.add_input(there, p1);
  prefix.add_output(there, p2);
  const auto back = prefix.add_transition("back");
  prefix.add_input(back, p2);
  prefix.add_output(back, p1);
  const auto once = analyse_reachability(prefix);
  EXPECT_TRUE(once.quasi_live);
  EXPECT_FALSE(once.deadlock);
  EXPECT_FALSE(once.live);
  EXPECT_EQ(once.terminal_sccs, 1U);
}

TEST(ReachabilityTest, WideTokenCountsAreExploredExactly) {
  // 300 tokens do not fit in an 8-bit cell: the exploration must widen, not wrap.
  PtNet net;
  const auto a = net.add_place("a", 300);
  const auto b = net.add_place("b");
  const auto t = net.add_transition("t");
  net.add_input(t, a);
  net.add_output(t, b);
  const auto r = analyse_reachability(net);
  EXPECT_EQ(r.states, 301U);
  EXPECT_EQ(r.max_tokens_in_place, 300U);
  EXPECT_TRUE(r.deadlock);
  EXPECT_EQ(r.deadlock_witness.size(), 300U);
}

using mrs::testing::run_mrs;

TEST(NetsCommandTest, BadInputExitsWithTwoAndAPlace) {
  const std::string path = ::testing::TempDir() + "/bad_net.yaml";
  {
    std::ofstream f(path);
    f << "task_net: x\ninitial_state: A\nconditions: []\nquadruples:\n  - [A, Grab, ~, B]\n";
  }
  const auto bad = run_mrs("nets check " + path);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find(path + ":5:"), std::string::npos) << bad.out;
  const auto missing = run_mrs("nets check /no/such/file.pnml");
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  const auto usage = run_mrs("nets frobnicate");
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
  EXPECT_EQ(run_mrs("--version").exit_code, 0);
}

TEST(NetsCommandTest, CheckJsonOnTheCommandLine) {
  const auto r = run_mrs("nets check --json " + kMcc + "/ERK-PT-000001/model.pnml");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"], 13);
  EXPECT_EQ(j["edges"], 30);
  EXPECT_EQ(j["live"], true);
}

}  // namespace
}  // namespace mrs::deduction
