// What the operator's page needs of a live session (docs/operator-protocol.md):
// - wireframes turned about the vertical (a drag's `yaw_rad`): the turn reaches the
//   simulation's wireframe, the deduction's alignment check and the plan, so two parts turned a
//   quarter turn weld where their turned welding spots meet, and do not where only unturned
//   spots would;
// - where each object is in its task net (`object_state`, and the welcome's `object_states`).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study_operator.hpp"

namespace mrs::session {
namespace {

/// A live operator that hands over `lines` one by one.
class Lines final : public OperatorSource {
 public:
  explicit Lines(std::vector<std::string> lines) : lines_(std::move(lines)) {}
  std::optional<Item> next() override {
    if (next_ == lines_.size()) return std::nullopt;
    ++next_;
    return mrs::testing::operator_item(lines_[next_ - 1], next_);
  }

 private:
  std::vector<std::string> lines_;
  std::size_t next_ = 0;
};

struct Outcome {
  RunResult result;
  std::vector<nlohmann::json> messages;
};

Outcome run_live(std::vector<std::string> lines) {
  Lines op(std::move(lines));
  Outcome out;
  RunOptions o;
  o.deterministic = true;
  o.live = &op;
  o.output = [&](const nlohmann::json& j) { out.messages.push_back(j); };
  auto r = run(mrs::testing::case_study(), o);
  EXPECT_TRUE(r) << r.error().message;
  if (r) out.result = std::move(*r);
  return out;
}

/// Both parts to the welding location, side by side along y (`dy` from its centre), each
/// turned to heading `yaw` (none: as they stand).
std::vector<std::string> side_by_side(double dy, const std::string& yaw) {
  const auto drag = [&](const std::string& id, double y) {
    return R"({"type":"drag","object":")" + id + R"(","to":"welding_location","offset_m":[0,)" +
           std::to_string(y) + "," + "0]" + (yaw.empty() ? "" : R"(,"yaw_rad":)" + yaw) + "}";
  };
  return {R"({"type":"hello","v":1})",
          R"({"type":"select","object":"metal_part_1"})",
          drag("metal_part_1", dy),
          R"({"type":"release","object":"metal_part_1"})",
          R"({"type":"select","object":"metal_part_2"})",
          drag("metal_part_2", -dy),
          R"({"type":"release","object":"metal_part_2"})"};
}

const ObjectState* object(const RunResult& r, const std::string& id) {
  for (const auto& o : r.objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

TEST(TurnedWireframeTest, PartsTurnedAQuarterWeldWhereTheirTurnedSpotsMeet) {
  // Each part's welding spots lie on its x axis, 8 cm from its centre. Turned a quarter turn,
  // they lie along y: parts 16 cm apart along y meet at the welding location's centre.
  const auto turned = run_live(side_by_side(0.08, "1.5707963267948966"));
  const auto& r = turned.result;
  EXPECT_EQ(exit_code(r), 0) << summary_text(r);
  const auto b = balance(r);
  EXPECT_EQ(b.tasks_deduced, 1u);
  EXPECT_EQ(b.tasks_done, 1u);
  EXPECT_EQ(b.requests_opened, 0u);
  ASSERT_EQ(r.tasks.size() > 0, true);
  EXPECT_EQ(r.tasks.back().task.action, "Weld_Metal_Part");
  const auto* c = object(r, "metal_part_1+metal_part_2");
  ASSERT_NE(c, nullptr) << summary_text(r);
  // The composite stands where the wireframes were: its centre on the location's centre.
  EXPECT_NEAR(c->solid.x(), 0.8, 0.01);
  EXPECT_NEAR(c->solid.y(), 0.0, 0.01);
  // The session's drag events say how each wireframe is turned.
  int drags = 0;
  for (const auto& m : turned.messages) {
    if (m.value("type", "") != "event" || m.value("kind", "") != "drag") continue;
    ++drags;
    EXPECT_NEAR(m.at("yaw_rad").get<double>(), std::numbers::pi / 2, 1e-9) << m.dump();
  }
  EXPECT_EQ(drags, 2);
}

TEST(TurnedWireframeTest, TheSamePlacesUnturnedDoNotWeld) {
  // Unturned, the spots of parts side by side along y are 16 cm apart: no weld is deduced, and
  // a drag without `yaw_rad` keeps the wireframe as it was (heading 0).
  const auto unturned = run_live(side_by_side(0.08, ""));
  const auto& r = unturned.result;
  EXPECT_EQ(exit_code(r), 0) << summary_text(r);
  EXPECT_EQ(balance(r).tasks_deduced, 0u);
  EXPECT_EQ(object(r, "metal_part_1+metal_part_2"), nullptr);
  for (const auto& m : unturned.messages) {
    if (m.value("type", "") == "event" && m.value("kind", "") == "drag")
      EXPECT_NEAR(m.at("yaw_rad").get<double>(), 0, 1e-12) << m.dump();
  }
}

TEST(TurnedWireframeTest, ABadHeadingIsRefusedAndChangesNothing) {
  auto lines = side_by_side(0.08, "1.5707963267948966");
  // Before the first part's drag: a heading that is not a number, and one out of range.
  lines.insert(
      lines.begin() + 2,
      {R"({"type":"drag","object":"metal_part_1","position":[0.8,0,0.04],"yaw_rad":"90"})",
       R"({"type":"drag","object":"metal_part_1","position":[0.8,0,0.04],"yaw_rad":1e4})"});
  const auto out = run_live(lines);
  int errors = 0;
  for (const auto& m : out.messages) {
    if (m.value("type", "") == "error") {
      ++errors;
      EXPECT_NE(m.value("error", "").find("yaw_rad"), std::string::npos) << m.dump();
    }
  }
  EXPECT_EQ(errors, 2);
  EXPECT_EQ(out.result.operator_errors, 2u);
  // The refused drags moved nothing: the weld is as without them.
  EXPECT_NE(object(out.result, "metal_part_1+metal_part_2"), nullptr);
}

/// The states `object_state` messages gave `id`, in order.
std::vector<std::string> states_of(const std::vector<nlohmann::json>& messages,
                                   const std::string& id) {
  std::vector<std::string> out;
  for (const auto& m : messages) {
    if (m.value("type", "") == "object_state" && m.value("object", "") == id)
      out.push_back(m.value("state", ""));
  }
  return out;
}

TEST(TaskNetStateTest, EachObjectsStateInItsNetIsToldAsItChanges) {
  auto lines = mrs::testing::parts_to_welding_location();
  lines.emplace_back(R"({"type":"hello","v":1,"ref":"late"})");  // once the weld is done
  const auto out = run_live(lines);
  ASSERT_EQ(exit_code(out.result), 0) << summary_text(out.result);
  // Part 1: traced from the start, taken (select), let go alone at the welding location.
  EXPECT_EQ(states_of(out.messages, "metal_part_1"),
            (std::vector<std::string>{"Free Position", "Metal_Part In Motion", "Free Position"}));
  // Part 2: let go beside it, the weld deduced.
  EXPECT_EQ(
      states_of(out.messages, "metal_part_2"),
      (std::vector<std::string>{"Free Position", "Metal_Part In Motion", "Welding Position"}));
  // The composite the weld made starts in the net's composite state; its parts are gone.
  const std::string c = "metal_part_1+metal_part_2";
  EXPECT_EQ(states_of(out.messages, c), std::vector<std::string>{"Welding Position"});
  for (const auto& m : out.messages) {
    if (m.value("type", "") == "object_state") {
      EXPECT_EQ(m.value("net", ""), "metal_part") << m.dump();
      if (m.value("object", "") == c)
        EXPECT_EQ(m.at("gone"), nlohmann::json({"metal_part_1", "metal_part_2"}));
    }
    // Objects of kinds no net takes (the obstacle, the pallet) have no state to tell.
    if (m.value("type", "") == "object_state") EXPECT_NE(m.value("object", ""), "obstacle");
  }
  // A page that says hello late is told the states as they are: the composite's alone.
  const auto late = std::find_if(out.messages.begin(), out.messages.end(), [](const auto& m) {
    return m.value("type", "") == "welcome" && m.value("ref", "") == "late";
  });
  ASSERT_NE(late, out.messages.end());
  EXPECT_EQ(late->at("object_states"),
            nlohmann::json::array(
                {{{"object", c}, {"net", "metal_part"}, {"state", "Welding Position"}}}))
      << late->at("object_states").dump();
}

}  // namespace
}  // namespace mrs::session
