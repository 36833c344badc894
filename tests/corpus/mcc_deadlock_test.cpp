// Corpus: the deadlock search with stubborn sets (`mrs nets check --deadlock`) gives the
// contest's answer on every Model Checking Contest model of the corpus, small and large, and the
// full exploration's on the small ones; every witness replays to a dead marking.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "deduction/reachability_checks.hpp"
#include "mrs/deduction/deadlock.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

// Model -> ReachabilityDeadlock, from a collection's EXPECTED.tsv.
std::map<std::string, bool> expected_deadlocks(const std::string& collection) {
  std::ifstream in(collection + "/EXPECTED.tsv");
  std::map<std::string, bool> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<std::string> f;
    for (std::string cell; std::getline(row, cell, '\t');) f.push_back(cell);
    if (f.size() >= 11) out[f[0]] = f[10] == "TRUE";
  }
  return out;
}

void expect_witness_is_a_deadlock(const PtNet& net, const DeadlockReport& r) {
  ReachabilityReport as_full;
  as_full.deadlock = r.deadlock;
  as_full.deadlock_witness = r.witness;
  as_full.deadlock_marking = r.deadlock_marking;
  test_support::expect_witness_reaches_the_deadlock(net, as_full);
}

TEST(MccDeadlockTest, ReducedSearchGivesTheFullAnswerOnEverySmallModel) {
  MRS_REQUIRE_CORPUS();
  const std::string mcc = mrs::testing::shared_data() + "/mcc";
  const auto expected = expected_deadlocks(mcc);
  ASSERT_EQ(expected.size(), 20U);
  for (const auto& [model, deadlock] : expected) {
    auto net = read_pnml_file(mcc + "/" + model + "/model.pnml");
    ASSERT_TRUE(net) << net.error().to_string();
    const auto r = find_deadlock(*net);
    EXPECT_TRUE(r.complete) << model;
    EXPECT_EQ(r.deadlock, deadlock) << model;
    EXPECT_EQ(r.deadlock, analyse_reachability(*net).deadlock) << model;
    if (r.deadlock) expect_witness_is_a_deadlock(*net, r);
  }
}

const char* const kLargeModels[] = {"Dekker-PT-015",    "ResAllocation-PT-R003C010",
                                    "NeoElection-PT-3", "Kanban-PT-00005",
                                    "FMS-PT-00005",     "SwimmingPool-PT-02"};

class MccLargeDeadlockTest : public ::testing::TestWithParam<const char*> {};

TEST_P(MccLargeDeadlockTest, ReducedSearchGivesTheContestAnswer) {
  MRS_REQUIRE_CORPUS();
  const std::string large = mrs::testing::shared_data() + "/mcc-large";
  if (!std::filesystem::is_directory(large)) {
    if (mrs::testing::corpus_required()) FAIL() << large << " not found";
    GTEST_SKIP() << large << " not found (the large models of the corpus)";
  }
  const auto expected = expected_deadlocks(large);
  const auto it = expected.find(GetParam());
  ASSERT_NE(it, expected.end()) << GetParam() << " is not in " << large << "/EXPECTED.tsv";
  auto net = read_pnml_file(large + "/" + it->first + "/model.pnml");
  ASSERT_TRUE(net) << net.error().to_string();
  const auto r = find_deadlock(*net);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.deadlock, it->second);
  if (r.deadlock) expect_witness_is_a_deadlock(*net, r);
}

INSTANTIATE_TEST_SUITE_P(Models, MccLargeDeadlockTest, ::testing::ValuesIn(kLargeModels),
                         mrs::testing::model_test_name);

}  // namespace
}  // namespace mrs::deduction
