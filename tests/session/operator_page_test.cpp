// What the operator's page needs of a live session (docs/operator-protocol.md):
// - wireframes turned about the vertical (a drag's `yaw_rad`): the turn reaches the
//   simulation's wireframe and the planner's alignment check (Aligned), so a part turned half a
//   turn meets another where its turned welding spot is, and not where the unturned spot was;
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

/// The case study with metal_part_2's welding spot on its west edge taken out: one spot left,
/// on its east edge (+x of its frame). Turned half a turn, that spot faces -x.
const config::Scenario& one_sided_part_2() {
  static const auto s = [] {
    std::string text = mrs::testing::case_study_text();
    const auto part = text.find("- id: metal_part_2");
    const std::string spot = "      - {name: west_edge, xyz: [-0.08, 0, 0.04], process: arc}\n";
    const auto at = text.find(spot, part);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) text.erase(at, spot.size());
    return mrs::testing::parse_variant(text);
  }();
  return s;
}

Outcome run_live(std::vector<std::string> lines,
                 const config::Scenario& s = mrs::testing::case_study()) {
  Lines op(std::move(lines));
  Outcome out;
  RunOptions o;
  o.deterministic = true;
  o.live = &op;
  o.output = [&](const nlohmann::json& j) { out.messages.push_back(j); };
  auto r = run(s, o);
  EXPECT_TRUE(r) << r.error().message;
  if (r) out.result = std::move(*r);
  return out;
}

/// Both parts to the welding location, side by side along x: metal_part_1 8 cm to the -x of
/// its centre, metal_part_2 8 cm to the +x (the case study's places, swapped); metal_part_2
/// turned to heading `yaw` (none: as it stands).
std::vector<std::string> side_by_side(const std::string& yaw) {
  const auto drag = [&](const std::string& id, double x, const std::string& turn) {
    return R"({"type":"drag","object":")" + id + R"(","to":"welding_location","offset_m":[)" +
           std::to_string(x) + ",0,0]" + (turn.empty() ? "" : R"(,"yaw_rad":)" + turn) + "}";
  };
  return {R"({"type":"hello","v":1})",
          R"({"type":"select","object":"metal_part_1"})",
          drag("metal_part_1", -0.08, ""),
          R"({"type":"release","object":"metal_part_1"})",
          R"({"type":"select","object":"metal_part_2"})",
          drag("metal_part_2", 0.08, yaw),
          R"({"type":"release","object":"metal_part_2"})"};
}

const ObjectState* object_named(const RunResult& r, const std::string& id) {
  for (const auto& o : r.objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

/// Whether a request opened that names the weld's Aligned check (as its constraint, or as the
/// check that got furthest): the welding spots do not meet.
bool spots_apart(const std::vector<nlohmann::json>& messages) {
  for (const auto& m : messages) {
    if (m.value("type", "") != "request_opened") continue;
    const auto& q = m.at("request");
    if (q.value("constraint", "") == "Aligned" ||
        q.value("message", "").find("Aligned") != std::string::npos)
      return true;
  }
  return false;
}

TEST(TurnedWireframeTest, APartTurnedHalfATurnMeetsWhereItsTurnedSpotIs) {
  // metal_part_2's one spot is on its east edge: turned half a turn and put east of
  // metal_part_1, it faces metal_part_1's east edge, and the weld's Aligned holds. (Its plan
  // then needs the operator for another reason: robot_1's wrist cannot turn the part half a
  // turn at that place within its joint limits. The welding spots are not the reason.)
  const auto turned = run_live(side_by_side("3.141592653589793"), one_sided_part_2());
  const auto& r = turned.result;
  const auto b = balance(r);
  EXPECT_EQ(b.tasks_deduced, 1u);
  ASSERT_FALSE(r.tasks.empty());
  EXPECT_EQ(r.tasks.back().task.action, "Weld_Metal_Part");
  EXPECT_FALSE(spots_apart(turned.messages));
  // The session's drag events say how each wireframe is turned.
  int drags = 0;
  for (const auto& m : turned.messages) {
    if (m.value("type", "") != "event" || m.value("kind", "") != "drag") continue;
    ++drags;
    const double want = m.value("object", "") == "metal_part_2" ? std::numbers::pi : 0;
    EXPECT_NEAR(std::abs(m.at("yaw_rad").get<double>()), want, 1e-9) << m.dump();
  }
  EXPECT_EQ(drags, 2);
}

TEST(TurnedWireframeTest, TheSamePlacesUnturnedDoNotWeld) {
  // Unturned, metal_part_2's one spot faces away from metal_part_1 (16 cm from its nearest):
  // the weld deduced (two parts let go on the welding location) cannot be planned, and asks
  // the operator; a drag without `yaw_rad` keeps the wireframe as it was (heading 0).
  const auto unturned = run_live(side_by_side(""), one_sided_part_2());
  const auto& r = unturned.result;
  EXPECT_EQ(exit_code(r), 4) << summary_text(r);
  const auto b = balance(r);
  EXPECT_EQ(b.tasks_deduced, 1u);
  EXPECT_EQ(b.requests_open, 1u);
  EXPECT_EQ(object_named(r, "metal_part_1+metal_part_2"), nullptr);
  for (const auto& m : unturned.messages) {
    if (m.value("type", "") == "event" && m.value("kind", "") == "drag") {
      EXPECT_NEAR(m.at("yaw_rad").get<double>(), 0, 1e-12) << m.dump();
    }
  }
  EXPECT_TRUE(spots_apart(unturned.messages));
}

TEST(TurnedWireframeTest, ABadHeadingIsRefusedAndChangesNothing) {
  auto lines = side_by_side("3.141592653589793");
  // Before the first part's drag: a heading that is not a number, and one out of range.
  lines.insert(
      lines.begin() + 2,
      {R"({"type":"drag","object":"metal_part_1","position":[0.8,0,0.04],"yaw_rad":"90"})",
       R"({"type":"drag","object":"metal_part_1","position":[0.8,0,0.04],"yaw_rad":1e4})"});
  const auto out = run_live(lines, one_sided_part_2());
  int errors = 0;
  for (const auto& m : out.messages) {
    if (m.value("type", "") == "error") {
      ++errors;
      EXPECT_NE(m.value("error", "").find("yaw_rad"), std::string::npos) << m.dump();
    }
  }
  EXPECT_EQ(errors, 2);
  EXPECT_EQ(out.result.operator_errors, 2u);
  // The refused drags never reached the session: two drag events, the weld deduced as without
  // them, and the spots meeting.
  int drags = 0;
  for (const auto& m : out.messages)
    drags += m.value("type", "") == "event" && m.value("kind", "") == "drag";
  EXPECT_EQ(drags, 2);
  EXPECT_EQ(balance(out.result).tasks_deduced, 1u);
  EXPECT_FALSE(spots_apart(out.messages));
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
  // The first welcome: every part in its net's initial state (no message before it).
  ASSERT_FALSE(out.messages.empty());
  EXPECT_EQ(out.messages.front().value("type", ""), "welcome");
  EXPECT_EQ(out.messages.front().at("object_states"),
            nlohmann::json::array(
                {{{"object", "metal_part_1"}, {"net", "metal_part"}, {"state", "Free Position"}},
                 {{"object", "metal_part_2"}, {"net", "metal_part"}, {"state", "Free Position"}}}));
  // Part 1: taken (select), let go alone at the welding location.
  EXPECT_EQ(states_of(out.messages, "metal_part_1"),
            (std::vector<std::string>{"Metal_Part In Motion", "Free Position"}));
  // Part 2: let go beside it, the weld deduced.
  EXPECT_EQ(states_of(out.messages, "metal_part_2"),
            (std::vector<std::string>{"Metal_Part In Motion", "Welding Position"}));
  // The composite the weld made starts in the net's composite state; its parts are gone.
  const std::string c = "metal_part_1+metal_part_2";
  EXPECT_EQ(states_of(out.messages, c), std::vector<std::string>{"Welding Position"});
  for (const auto& m : out.messages) {
    if (m.value("type", "") == "object_state") {
      EXPECT_EQ(m.value("net", ""), "metal_part") << m.dump();
      if (m.value("object", "") == c) {
        EXPECT_EQ(m.at("gone"), nlohmann::json({"metal_part_1", "metal_part_2"}));
      }
    }
    // Objects of kinds no net takes (the obstacle, the pallet) have no state to tell.
    if (m.value("type", "") == "object_state") {
      EXPECT_NE(m.value("object", ""), "obstacle");
    }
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
