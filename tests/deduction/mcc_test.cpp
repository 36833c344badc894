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

// A net of one-token steps: places, each with its initial tokens, and transitions each moving a
// token from one place to another ("from>to").
PtNet steps(std::vector<std::pair<std::string, std::uint32_t>> places, std::vector<std::string> moves) {
  PtNet net;
  for (const auto& [id, tokens] : places) net.add_place(id, tokens);
  for (const auto& m : moves) {
    const auto gt = m.find('>');
    const auto t = net.add_transition(m);
    net.add_input(t, *net.find_place(m.substr(0, gt)));
    net.add_output(t, *net.find_place(m.substr(gt + 1)));
  }
  return net;
}

// Liveness when the graph is not one strongly connected component (the search over terminal
// components) and when it is (the sweeps back to the initial marking).
TEST(ReachabilityTest, LivenessLooksAtEveryTerminalComponent) {
  // A token in `start` goes left or right and then loops there for ever: two terminal
  // components, each with one transition, no deadlock, every transition fires.
  const auto r = analyse_reachability(
      steps({{"start", 1}, {"left", 0}, {"right", 0}}, {"start>left", "start>right", "left>left", "right>right"}));
  EXPECT_EQ(r.states, 3U);
  EXPECT_EQ(r.edges, 4U);
  EXPECT_FALSE(r.deadlock);
  EXPECT_TRUE(r.quasi_live);
  EXPECT_FALSE(r.live);
  EXPECT_EQ(r.terminal_sccs, 2U);

  // Both ways lead back to the start: one component holding every transition.
  const auto live = analyse_reachability(steps({{"a", 1}, {"b", 0}, {"c", 0}}, {"a>b", "a>c", "b>a", "c>a"}));
  EXPECT_TRUE(live.live);
  EXPECT_EQ(live.terminal_sccs, 1U);

  // A first step that never comes back: the one terminal component lacks it.
  const auto once = analyse_reachability(steps({{"p0", 1}, {"p1", 0}, {"p2", 0}}, {"p0>p1", "p1>p2", "p2>p1"}));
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
