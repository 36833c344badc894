#include "mrs/deduction/pnml.hpp"

#include <gtest/gtest.h>

#include "mrs/deduction/reachability.hpp"
#include "mrs/deduction/task_net.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

const std::string kDialects = mrs::testing::shared_data() + "/pnml-dialects/";

// The net of files 01-05, in a form independent of ids and order.
struct Shape {
  std::map<std::string, std::uint32_t> initial;  // by place name or id
  std::multiset<std::string> arcs;
  friend bool operator==(const Shape&, const Shape&) = default;
};

Shape shape(const PtNet& net) {
  Shape s;
  const auto label = [](const auto& node) {
    std::string n = node.id;
    for (auto& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return n;
  };
  for (const auto& p : net.places) s.initial[label(p)] = p.initial;
  for (const auto& t : net.transitions) {
    for (const auto& a : t.pre) {
      s.arcs.insert(label(net.places[a.place]) + "->" + label(t) + "/" + std::to_string(a.weight));
    }
    for (const auto& a : t.post) {
      s.arcs.insert(label(t) + "->" + label(net.places[a.place]) + "/" + std::to_string(a.weight));
    }
  }
  return s;
}

TEST(PnmlTest, FiveDialectsYieldTheSameNet) {
  const char* files[] = {"01-standard-ptnet.pnml", "02-pm4py-style.pnml",
                         "03-snakes-style-no-page.pnml", "04-nested-pages-refnodes.pnml",
                         "05-pipe-style.pnml"};
  std::optional<Shape> reference;
  for (const char* f : files) {
    auto net = read_pnml_file(kDialects + f);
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

TEST(PnmlTest, InhibitorArcIsAClearErrorNotANormalArc) {
  auto net = read_pnml_file(kDialects + "06-inhibitor-variants.pnml");
  ASSERT_FALSE(net);
  const auto& d = net.error().items();
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(d[0].line, 17);
  EXPECT_GT(d[0].column, 0);
  EXPECT_NE(d[0].message.find("a5"), std::string::npos);
  EXPECT_NE(d[0].message.find("inhibitor"), std::string::npos);
}

TEST(PnmlTest, OtherSpellingsOfSpecialArcsAreRejectedToo) {
  const std::string head =
      R"(<pnml><net id="n"><page id="g"><place id="p"/><transition id="t"/>)";
  const std::string tail = "</page></net></pnml>";
  for (const std::string arc :
       {R"(<arc id="a" source="p" target="t"><arctype><text>inhibitor</text></arctype></arc>)",
        R"(<arc id="a" source="p" target="t" type="tapnInhibitor"/>)",
        R"(<arc id="a" source="p" target="t" type="reset"/>)",
        R"(<inhibitor><arc id="a" source="p" target="t"/></inhibitor>)"}) {
    auto net = read_pnml(head + arc + tail, "x.pnml");
    EXPECT_FALSE(net) << arc;
  }
}

TEST(PnmlTest, BadInputGetsEveryProblemWithItsPlace) {
  const std::string text = R"(<pnml><net id="n"><page id="g">
<place id="p"><initialMarking><text>many</text></initialMarking></place>
<place id="p"/>
<transition id="t"/>
<arc id="a1" source="p" target="nowhere"/>
<arc id="a2" source="t" target="t"/>
</page></net></pnml>)";
  auto net = read_pnml(text, "bad.pnml");
  ASSERT_FALSE(net);
  const auto msg = net.error().to_string();
  EXPECT_NE(msg.find("bad.pnml:2:"), std::string::npos) << msg;  // not an integer
  EXPECT_NE(msg.find("bad.pnml:3:"), std::string::npos) << msg;  // duplicate id
  EXPECT_NE(msg.find("unknown target 'nowhere'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must join a place and a transition"), std::string::npos) << msg;
}

TEST(PnmlTest, NotXmlIsReportedWithALine) {
  auto net = read_pnml("<pnml><net id='n'>\n<place id='p'>\n</pnml>", "broken.pnml");
  ASSERT_FALSE(net);
  EXPECT_NE(net.error().to_string().find("not well-formed XML"), std::string::npos);
  auto empty = read_pnml("", "empty.pnml");
  EXPECT_FALSE(empty);
}

TEST(PnmlTest, RoundTripKeepsTheNetAndToolSpecificContent) {
  auto net = read_pnml_file(kDialects + "07-tasknet-quadruples.pnml");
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
      EXPECT_EQ(again->transitions[i].tool_specific[k].xml, net->transitions[i].tool_specific[k].xml);
    }
  }
  EXPECT_EQ(again->tool_specific.size(), net->tool_specific.size());
}

TEST(PnmlTest, TaskNetCarriedInToolSpecificIsRead) {
  auto net = read_pnml_file(kDialects + "07-tasknet-quadruples.pnml");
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
