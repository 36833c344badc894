#include "mrs/core/strong_id.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mrs::core
