#include "mrs/core/result.hpp"

#include <gtest/gtest.h>

#include <string>

namespace mrs::core {
namespace {

Result<int> parse_positive(int v) {
  if (v <= 0) return Failure{Error{"not positive: " + std::to_string(v)}};
  return v;
}

TEST(ResultTest, HoldsValueOrError) {
  const auto good = parse_positive(3);
  ASSERT_TRUE(good);
  EXPECT_EQ(*good, 3);
  const auto bad = parse_positive(-1);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "not positive: -1");
}

TEST(ResultTest, StatusOkHasNoError) {
  EXPECT_TRUE(ok().has_value());
  const Status failed = Failure{Error{"x"}};
  EXPECT_FALSE(failed.has_value());
}

}  // namespace
}  // namespace mrs::core
