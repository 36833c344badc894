#include "mrs/deduction/pnml.hpp"

#include <gtest/gtest.h>

#include "mrs/deduction/reachability.hpp"
#include "mrs/deduction/task_net.hpp"
#include "pnml_shape.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

using test_support::Shape;
using test_support::shape;

TEST(PnmlTest, ProjectNetRoundTripsThroughStrictPnml) {
  auto net = read_pnml_file(mrs::testing::test_data() + "/nets/two_philosophers.pnml");
  ASSERT_TRUE(net) << net.error().to_string();
  EXPECT_EQ(net->places.size(), 8U);
  EXPECT_EQ(net->transitions.size(), 6U);
  const std::string written = write_pnml(*net);
  EXPECT_NE(written.find("http://www.pnml.org/version-2009/grammar/ptnet"), std::string::npos);
  auto again = read_pnml(written, "round-trip.pnml");
  ASSERT_TRUE(again) << again.error().to_string();
  EXPECT_EQ(shape(*again), shape(*net));
  EXPECT_EQ(shape(*net).initial.at("fork1"), 1U);
}

TEST(PnmlTest, OtherSpellingsOfSpecialArcsAreRejectedToo) {
  const std::string head = R"(<pnml><net id="n"><page id="g"><place id="p"/><transition id="t"/>)";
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

}  // namespace
}  // namespace mrs::deduction
