#include "mrs/deduction/task_net.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace mrs::deduction {
namespace {

const std::string kMetalPart = std::string(MRS_SOURCE_DIR) + "/config/nets/metal_part.yaml";

// Where the operator let go, as the world would answer; counts how often each condition is asked.
class FakeRelease : public ConditionEvaluator {
 public:
  bool at_welding = false;
  bool other_at_welding = false;
  bool inside_workspace = false;
  std::map<std::string, int> asked;

  bool holds(const std::string& c) override {
    ++asked[c];
    if (c == "TwoObjectsInWeldingPosition") return at_welding && other_at_welding;
    if (c == "OneObjectInWeldingPosition") return at_welding && !other_at_welding;
    if (c == "InsideWorkspace") return inside_workspace || at_welding;
    ADD_FAILURE() << "unexpected condition " << c;
    return false;
  }
};

class MetalPartNetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto tn = load_task_net_file(kMetalPart);
    ASSERT_TRUE(tn) << tn.error().to_string();
    auto c = CompiledTaskNet::build(std::move(*tn));
    ASSERT_TRUE(c) << c.error().to_string();
    net_ = *c;
  }
  CompiledTaskNet::StateId state(const char* s) const { return *net_->state(s); }
  std::vector<std::string> actions(const CompiledTaskNet::Trace& t) const {
    std::vector<std::string> out;
    for (std::uint8_t i = 0; i < t.action_count; ++i) out.push_back(net_->action_of(t.actions[i]));
    return out;
  }
  // Grasp, then release with `where`.
  CompiledTaskNet::Trace move(const char* from, FakeRelease& where) const {
    FakeRelease none;
    const auto g = net_->on_event(state(from), LogicalEvent::kGrasp, none);
    EXPECT_TRUE(g.accepted);
    EXPECT_EQ(net_->state_name(g.state), "Metal_Part In Motion");
    return net_->on_event(g.state, LogicalEvent::kRelease, where);
  }
  std::shared_ptr<const CompiledTaskNet> net_;
};

TEST_F(MetalPartNetTest, ShipsExactlyTheTableOfTheDesign) {
  const auto& n = net_->net();
  EXPECT_EQ(n.quadruples.size(), 8U);
  EXPECT_EQ(n.initial_state, "Free Position");
  EXPECT_EQ(n.composite_initial_state, "Welding Position");
  const std::set<std::string> actions{"Move_Metal_Part", "Weld_Metal_Part"};
  EXPECT_EQ(n.actions(), actions);
  EXPECT_EQ(n.states().size(), 5U);
}

TEST_F(MetalPartNetTest, GraspFromFreePositionMovesToInMotionWithoutAction) {  // thesis 3.3.1.6
  FakeRelease none;
  const auto t = net_->on_event(state("Free Position"), LogicalEvent::kGrasp, none);
  ASSERT_TRUE(t.accepted);
  EXPECT_EQ(net_->state_name(t.state), "Metal_Part In Motion");
  EXPECT_EQ(t.action_count, 0);
  EXPECT_TRUE(none.asked.empty());  // a grasp asks the world nothing
}

TEST_F(MetalPartNetTest, FirstPartOnTheWeldingLocationGivesNoActionAndFreePosition) {  // 5.3
  FakeRelease w;
  w.at_welding = true;
  const auto t = move("Free Position", w);
  EXPECT_EQ(net_->state_name(t.state), "Free Position");
  EXPECT_TRUE(actions(t).empty());
}

TEST_F(MetalPartNetTest, SecondPartOnTheWeldingLocationGivesWeld) {  // 5.3
  FakeRelease w;
  w.at_welding = true;
  w.other_at_welding = true;
  const auto t = move("Free Position", w);
  EXPECT_EQ(net_->state_name(t.state), "Welding Position");
  EXPECT_EQ(actions(t), std::vector<std::string>{"Weld_Metal_Part"});
  for (const auto& [c, n] : w.asked) EXPECT_EQ(n, 1) << c;  // each condition once per event
}

TEST_F(MetalPartNetTest, PartReleasedElsewhereInTheWorkspaceGivesMove) {  // 5.3
  FakeRelease w;
  w.inside_workspace = true;
  const auto t = move("Free Position", w);
  EXPECT_EQ(net_->state_name(t.state), "Free Position");
  EXPECT_EQ(actions(t), std::vector<std::string>{"Move_Metal_Part"});
  for (const auto& [c, n] : w.asked) EXPECT_EQ(n, 1) << c;
}

TEST_F(MetalPartNetTest, CompositeFromWeldingPositionToThePalletGivesMove) {  // 5.4
  FakeRelease pallet;
  pallet.inside_workspace = true;
  const auto t = move(net_->net().composite_initial_state.c_str(), pallet);
  EXPECT_EQ(actions(t), std::vector<std::string>{"Move_Metal_Part"});
}

TEST_F(MetalPartNetTest, ReleaseOutsideEveryWorkspaceIsUndefinedWithoutAction) {
  FakeRelease outside;
  const auto t = move("Free Position", outside);
  EXPECT_EQ(net_->state_name(t.state), "Undefined Position");
  EXPECT_TRUE(actions(t).empty());
  // AnyOtherPosition is the fallback: it is never asked, the others are asked once each.
  EXPECT_EQ(outside.asked.count("AnyOtherPosition"), 0U);
  const auto again = move("Undefined Position", outside);  // and it can be picked up again
  EXPECT_EQ(net_->state_name(again.state), "Undefined Position");
}

TEST_F(MetalPartNetTest, EventsTheNetDoesNotTakeAreNotAccepted) {
  FakeRelease none;
  const auto release = net_->on_event(state("Free Position"), LogicalEvent::kRelease, none);
  EXPECT_FALSE(release.accepted);
  EXPECT_EQ(net_->state_name(release.state), "Free Position");
  const auto grasp = net_->on_event(state("Metal_Part In Motion"), LogicalEvent::kGrasp, none);
  EXPECT_FALSE(grasp.accepted);
}

TEST_F(MetalPartNetTest, QuadrupleOrderDoesNotMatter) {
  TaskNet shuffled = net_->net();
  std::mt19937 rng(7);
  std::shuffle(shuffled.quadruples.begin(), shuffled.quadruples.end(), rng);
  EXPECT_EQ(shuffled, net_->net());
  auto c = CompiledTaskNet::build(shuffled);
  ASSERT_TRUE(c);
  FakeRelease w;
  w.at_welding = true;
  w.other_at_welding = true;
  FakeRelease none;
  const auto g = (*c)->on_event(*(*c)->state("Free Position"), LogicalEvent::kGrasp, none);
  const auto t = (*c)->on_event(g.state, LogicalEvent::kRelease, w);
  EXPECT_EQ((*c)->state_name(t.state), "Welding Position");
}

TEST_F(MetalPartNetTest, SurvivesAPnmlRoundTrip) {
  const PtNet compiled = net_->net().compile();
  auto back = read_pnml(write_pnml(compiled), "metal_part.pnml");
  ASSERT_TRUE(back) << back.error().to_string();
  auto tn = TaskNet::from_pt_net(*back);
  ASSERT_TRUE(tn) << tn.error().to_string();
  EXPECT_EQ(*tn, net_->net());
}

TEST_F(MetalPartNetTest, AnalysisFindsNoNondeterminismAndEveryStateReachable) {
  const PtNet compiled = net_->net().compile();
  const auto r = analyse_reachability(compiled);
  EXPECT_TRUE(r.live);
  EXPECT_TRUE(r.one_safe);
  const auto report = analyse_task_net(net_->net(), compiled, r);
  EXPECT_TRUE(report.nondeterminism.empty());
  EXPECT_TRUE(report.unreachable_states.empty());
}

TEST(TaskNetAnalysisTest, ReportsNondeterminismAndUnreachableStates) {
  auto tn = load_task_net(R"(
task_net: sloppy
initial_state: A
conditions:
  - {name: Grasp, kind: event}
  - {name: Near, kind: position}
  - {name: Far, kind: position}
quadruples:
  - [A, Grasp, ~, B]
  - [A, Grasp, Pick, C]
  - [B, Near, ~, A]
  - [B, Far, ~, A]
  - [D, Grasp, ~, A]
)",
                          "sloppy.yaml");
  ASSERT_TRUE(tn) << tn.error().to_string();
  const auto compiled = tn->compile();
  const auto report = analyse_task_net(*tn, compiled, analyse_reachability(compiled));
  EXPECT_EQ(report.nondeterminism.size(), 2U);  // the two grasps from A; Near/Far from B
  EXPECT_EQ(report.unreachable_states, std::vector<std::string>{"D"});
}

TEST(TaskNetYamlTest, ReportsEveryProblemWithLineColumnAndAHint) {
  auto tn = load_task_net(R"(task_net: bad
initial_stat: A
conditions:
  - {name: Grasp, kind: event}
  - {name: Near, kind: place}
quadruples:
  - [A, Grasp, ~, B]
  - [B, Nera, ~, A]
  - [B, Near, A]
)",
                          "bad.yaml");
  ASSERT_FALSE(tn);
  const auto msg = tn.error().to_string();
  EXPECT_NE(msg.find("bad.yaml:2:1: unknown key 'initial_stat' in a task net; did you mean "
                     "'initial_state'?"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("bad.yaml:5:"), std::string::npos) << msg;  // kind: place
  EXPECT_NE(msg.find("condition 'Nera' is not declared; did you mean 'Near'?"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("bad.yaml:9:"), std::string::npos) << msg;  // three fields
}

TEST(TaskNetYamlTest, NotYamlOrEmptyIsAnError) {
  EXPECT_FALSE(load_task_net("", "empty.yaml"));
  EXPECT_FALSE(load_task_net("quadruples: [unclosed", "broken.yaml"));
  EXPECT_FALSE(load_task_net_file("/nonexistent/net.yaml"));
}

}  // namespace
}  // namespace mrs::deduction

namespace mrs::deduction {
namespace {

// Found by fuzzing (tests/data/fuzz/task_net): a condition without a name made the loader look
// up the place of a key the map lacks, and yaml-cpp threw out of it. Now it is a diagnostic with
// a line, like every other problem of the file.
TEST(TaskNetYamlTest, AConditionWithoutANameIsADiagnosticNotAnException) {
  auto tn = load_task_net(R"(task_net: t
object_kinds: [part]
initial_state: A
conditions:
  - {nase, kind: event}
  - {kind: position, group: g}
quadruples:
  - [A, Grasp, ~, B]
)",
                          "nameless.yaml");
  ASSERT_FALSE(tn);
  for (const auto& d : tn.error().items()) EXPECT_GT(d.line, 0) << d.message;
  EXPECT_NE(tn.error().to_string().find("nameless.yaml:5:"), std::string::npos)
      << tn.error().to_string();
}

}  // namespace
}  // namespace mrs::deduction
