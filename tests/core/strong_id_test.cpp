#include "mrs/core/strong_id.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "mrs/core/plan.hpp"

#include <type_traits>
#include <unordered_set>

namespace mrs::core {
namespace {

using RobotId = Id<struct RobotTag>;
using ObjectId = Id<struct ObjectTag>;

TEST(StrongIdTest, DefaultIsInvalidAndIdsCompare) {
  EXPECT_FALSE(RobotId{}.valid());
  EXPECT_TRUE(RobotId{1}.valid());
  EXPECT_LT(RobotId{1}, RobotId{2});
  EXPECT_EQ(RobotId{7}, RobotId{7});
  std::unordered_set<RobotId> set{RobotId{1}, RobotId{1}, RobotId{2}};
  EXPECT_EQ(set.size(), 2U);
}

TEST(StrongIdTest, DifferentTagsDoNotConvert) {
  static_assert(!std::is_convertible_v<RobotId, ObjectId>);
  static_assert(!std::is_convertible_v<unsigned, RobotId>);
  static_assert(!std::is_convertible_v<RobotId, unsigned>);
  EXPECT_EQ(to_string(ObjectId{42}), "42");
}

TEST(StrongIdTest, NamesAreTypedStringsThatDoNotConvert) {
  static_assert(!std::is_convertible_v<core::RobotId, core::ObjectId>);
  static_assert(!std::is_convertible_v<std::string, core::StepId>);
  static_assert(!std::is_convertible_v<const char*, core::StepId>);
  static_assert(!std::is_convertible_v<core::StepId, std::string>);
  const core::RobotId a{"robot_1"}, b{"robot_2"};
  EXPECT_LT(a, b);
  EXPECT_EQ(a, core::RobotId{std::string("robot_1")});
  EXPECT_EQ(a.str(), "robot_1");
  EXPECT_EQ(fmt::format("{} then {}", a, b), "robot_1 then robot_2");
  EXPECT_TRUE(core::ObjectId{}.empty());
  std::unordered_set<core::StepId> set{core::StepId{"s1"}, core::StepId{"s1"}, core::StepId{"s2"}};
  EXPECT_EQ(set.size(), 2U);
  const auto step = core::plan_step("s2", "robot_1", core::Primitive{}, {"s1"});
  EXPECT_EQ(step.after, (std::vector<core::StepId>{core::StepId{"s1"}}));
  EXPECT_EQ(core::strings_of(step.after), (std::vector<std::string>{"s1"}));
}

}  // namespace
}  // namespace mrs::core
