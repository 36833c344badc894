// Corpus: every model of the Model Checking Contest validation set gives exactly the numbers in
// its EXPECTED.tsv, through the same JSON the command line prints. The model names are fixed
// here so that the list of tests is the same whether or not the corpus is present.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "deduction/reachability_checks.hpp"
#include "mrs/deduction/net_report.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

std::string mcc() { return mrs::testing::shared_data() + "/mcc"; }

const char* const kModels[] = {"ResAllocation-PT-R002C002",
                               "ERK-PT-000001",
                               "Eratosthenes-PT-010",
                               "Angiogenesis-PT-01",
                               "DoubleExponent-PT-001",
                               "DatabaseWithMutex-PT-02",
                               "TokenRing-PT-005",
                               "CircularTrains-PT-012",
                               "Philosophers-PT-000005",
                               "DrinkVendingMachine-PT-02",
                               "IBM319-PT-none",
                               "FMS-PT-00002",
                               "Dekker-PT-010",
                               "GPPP-PT-C0001N0000000001",
                               "SmallOperatingSystem-PT-MT0016DC0008",
                               "Peterson-PT-2",
                               "JoinFreeModules-PT-0003",
                               "RefineWMG-PT-002002",
                               "SatelliteMemory-PT-X00100Y0003",
                               "SwimmingPool-PT-01"};

struct Expected {
  std::string model;
  std::uint64_t states, edges, max_in_place, max_per_marking;
  bool deadlock, quasi_live, live, one_safe;
};

std::map<std::string, Expected> read_expected() {
  std::ifstream in(mcc() + "/EXPECTED.tsv");
  std::map<std::string, Expected> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<std::string> f;
    for (std::string cell; std::getline(row, cell, '\t');) f.push_back(cell);
    if (f.size() < 14) continue;
    out[f[0]] = {f[0],
                 std::stoull(f[6]),
                 std::stoull(f[7]),
                 std::stoull(f[8]),
                 std::stoull(f[9]),
                 f[10] == "TRUE",
                 f[11] == "TRUE",
                 f[12] == "TRUE",
                 f[13] == "TRUE"};
  }
  return out;
}

class MccTest : public ::testing::TestWithParam<const char*> {};

TEST_P(MccTest, ReachabilityMatchesTheContestAnswers) {
  MRS_REQUIRE_CORPUS();
  const auto expected = read_expected();
  const auto it = expected.find(GetParam());
  ASSERT_NE(it, expected.end()) << GetParam() << " is not in " << mcc() << "/EXPECTED.tsv";
  const Expected& e = it->second;
  auto net = read_pnml_file(mcc() + "/" + e.model + "/model.pnml");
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

INSTANTIATE_TEST_SUITE_P(Models, MccTest, ::testing::ValuesIn(kModels),
                         mrs::testing::model_test_name);

TEST(MccSetTest, TheExpectedAnswersListExactlyTheseModels) {
  MRS_REQUIRE_CORPUS();
  const auto expected = read_expected();
  std::set<std::string> listed;
  for (const auto& [name, e] : expected) listed.insert(name);
  EXPECT_EQ(listed, std::set<std::string>(std::begin(kModels), std::end(kModels)));
}

TEST(MccReachabilityTest, DeadlockWitnessIsAShortestFiringSequence) {
  MRS_REQUIRE_CORPUS();
  auto net = read_pnml_file(mcc() + "/ResAllocation-PT-R002C002/model.pnml");
  ASSERT_TRUE(net);
  test_support::expect_witness_reaches_the_deadlock(*net, analyse_reachability(*net));
}

// Several threads give the very report one thread gives, on nets of every shape the contest has,
// whatever the rounds a level is expanded in.
TEST(MccReachabilityTest, ThreadsDoNotChangeTheAnswer) {
  MRS_REQUIRE_CORPUS();
  for (const char* model : {"Philosophers-PT-000005", "IBM319-PT-none", "Peterson-PT-2",
                            "TokenRing-PT-005", "Dekker-PT-010", "SwimmingPool-PT-01"}) {
    auto net = read_pnml_file(mcc() + "/" + model + "/model.pnml");
    ASSERT_TRUE(net) << model;
    const auto one = analyse_reachability(*net);
    const auto three = analyse_reachability(*net, {.threads = 3, .min_parallel_level = 1});
    EXPECT_EQ(reachability_json(*net, one), reachability_json(*net, three)) << model;
    // Levels in rounds of 500 states, each split between the threads.
    const auto rounds =
        analyse_reachability(*net, {.threads = 3, .min_parallel_level = 1, .round_states = 500});
    EXPECT_EQ(reachability_json(*net, one), reachability_json(*net, rounds)) << model;
    EXPECT_EQ(one.place_bounds, three.place_bounds) << model;
    EXPECT_EQ(one.deadlock_marking, three.deadlock_marking) << model;
    const auto limited =
        analyse_reachability(*net, {.max_states = 1000, .threads = 2, .min_parallel_level = 1});
    const auto limited_one = analyse_reachability(*net, {.max_states = 1000});
    EXPECT_EQ(reachability_json(*net, limited), reachability_json(*net, limited_one)) << model;
  }
}

TEST(MccNetsCommandTest, CheckJsonOnTheCommandLine) {
  MRS_REQUIRE_CORPUS();
  const auto r = mrs::testing::run_mrs("nets check --json " + mcc() + "/ERK-PT-000001/model.pnml");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"], 13);
  EXPECT_EQ(j["edges"], 30);
  EXPECT_EQ(j["live"], true);
}

}  // namespace
}  // namespace mrs::deduction
