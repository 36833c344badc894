// Corpus: the PNML dialects found in the wild (PNML of other tools) read as one net.

#include <gtest/gtest.h>

#include "deduction/pnml_shape.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "mrs/deduction/task_net.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

using test_support::Shape;
using test_support::shape;

std::string dialect(const char* file) {
  return mrs::testing::shared_data() + "/pnml-dialects/" + file;
}

TEST(PnmlDialectTest, FiveDialectsYieldTheSameNet) {
  MRS_REQUIRE_CORPUS();
  const char* files[] = {"01-standard-ptnet.pnml", "02-pm4py-style.pnml",
                         "03-snakes-style-no-page.pnml", "04-nested-pages-refnodes.pnml",
                         "05-pipe-style.pnml"};
  std::optional<Shape> reference;
  for (const char* f : files) {
    auto net = read_pnml_file(dialect(f));
    ASSERT_TRUE(net) << f << "\n" << net.error().to_string();
    const auto s = shape(*net);
    if (!reference) reference = s;
    EXPECT_EQ(s, *reference) << f;
    const auto r = analyse_reachability(*net);
    EXPECT_EQ(r.states, 3U) << f;
    EXPECT_EQ(r.edges, 3U) << f;
    EXPECT_FALSE(r.deadlock) << f;
    EXPECT_TRUE(r.live) << f;
    EXPECT_EQ(r.max_tokens_in_place, 2U) << f;
  }
  EXPECT_EQ(reference->initial.at("p1"), 2U);
}

TEST(PnmlDialectTest, InhibitorArcIsAClearErrorNotANormalArc) {
  MRS_REQUIRE_CORPUS();
  auto net = read_pnml_file(dialect("06-inhibitor-variants.pnml"));
  ASSERT_FALSE(net);
  const auto& d = net.error().items();
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(d[0].line, 17);
  EXPECT_GT(d[0].column, 0);
  EXPECT_NE(d[0].message.find("a5"), std::string::npos);
  EXPECT_NE(d[0].message.find("inhibitor"), std::string::npos);
}

TEST(PnmlDialectTest, RoundTripKeepsTheNetAndToolSpecificContent) {
  MRS_REQUIRE_CORPUS();
  auto net = read_pnml_file(dialect("07-tasknet-quadruples.pnml"));
  ASSERT_TRUE(net) << net.error().to_string();
  const std::string written = write_pnml(*net);
  EXPECT_NE(written.find("http://www.pnml.org/version-2009/grammar/ptnet"), std::string::npos);
  auto again = read_pnml(written, "round-trip.pnml");
  ASSERT_TRUE(again) << again.error().to_string();
  EXPECT_EQ(shape(*again), shape(*net));
  ASSERT_EQ(again->transitions.size(), net->transitions.size());
  for (std::size_t i = 0; i < net->transitions.size(); ++i) {
    ASSERT_EQ(again->transitions[i].tool_specific.size(), net->transitions[i].tool_specific.size());
    for (std::size_t k = 0; k < net->transitions[i].tool_specific.size(); ++k) {
      EXPECT_EQ(again->transitions[i].tool_specific[k].xml,
                net->transitions[i].tool_specific[k].xml);
    }
  }
  EXPECT_EQ(again->tool_specific.size(), net->tool_specific.size());
}
TEST(PnmlDialectTest, TaskNetCarriedInToolSpecificIsRead) {
  MRS_REQUIRE_CORPUS();
  auto net = read_pnml_file(dialect("07-tasknet-quadruples.pnml"));
  ASSERT_TRUE(net);
  auto tn = TaskNet::from_pt_net(*net);
  ASSERT_TRUE(tn) << tn.error().to_string();
  EXPECT_EQ(tn->initial_state, "idle");
  EXPECT_EQ(tn->quadruples.size(), 5U);
  const std::set<std::string> actions{"PickPart1", "PickPart2", "PlacePart1", "PlacePart2"};
  EXPECT_EQ(tn->actions(), actions);
  const auto& q3 = tn->quadruples[2];
  EXPECT_EQ(q3.event, "Release");
  EXPECT_EQ(q3.guard, "AnyOtherPosition");
  EXPECT_TRUE(q3.action.empty());
  const auto report = analyse_task_net(*tn, *net, analyse_reachability(*net));
  EXPECT_TRUE(report.nondeterminism.empty());
  EXPECT_TRUE(report.unreachable_states.empty());
}
}  // namespace
}  // namespace mrs::deduction
