// The arithmetic of the benchmarks' figures (bench/bench_common.hpp): a figure must be what it
// names, so its formula is checked here on cases with known answers.

#include <gtest/gtest.h>

#include <cmath>

#include "../../bench/bench_common.hpp"

namespace mrs::bench {
namespace {

TEST(BenchArithmeticTest, PercentileIsTheNearestRank) {
  const std::vector<double> v = {5, 1, 4, 2, 3};  // unsorted on purpose
  EXPECT_EQ(percentile(v, 0.0), 1);               // the smallest, not the largest
  EXPECT_EQ(percentile(v, 0.2), 1);
  EXPECT_EQ(percentile(v, 0.5), 3);
  EXPECT_EQ(percentile(v, 0.99), 5);
  EXPECT_EQ(percentile(v, 1.0), 5);
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_EQ(percentile(hundred, 0.5), 50);
  EXPECT_EQ(percentile(hundred, 0.99), 99);
}

TEST(BenchArithmeticTest, LostPercentIsOverWhatWasOffered) {
  EXPECT_DOUBLE_EQ(lost_percent(1000, 990), 1.0);
  EXPECT_DOUBLE_EQ(lost_percent(1000, 1000), 0.0);
  EXPECT_TRUE(std::isnan(lost_percent(0, 0)));
}

TEST(BenchArithmeticTest, CountsThatCannotBeTrueAreRefused) {
  EXPECT_FALSE(implausible(1000, 990, 0));
  EXPECT_FALSE(implausible(1000, 1000, 0));
  // More received than offered: the quiet run's -1.126 % came from counting the drivers' own
  // joint states on the same topics.
  ASSERT_TRUE(implausible(1000, 1011, 0));
  EXPECT_NE(implausible(1000, 1011, 0)->find("another writer"), std::string::npos);
  // A stamp from before the stream: its latency would be measured against that stamp.
  ASSERT_TRUE(implausible(1000, 990, 3));
}

}  // namespace
}  // namespace mrs::bench
