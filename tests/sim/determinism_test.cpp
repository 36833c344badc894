#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "determinism_scene.hpp"
#include "test_data.hpp"

namespace mrs::sim {
namespace {

std::string run_probe(std::uint64_t seed) {
  const std::string cmd =
      std::string(MRS_SIM_PROBE) + " " + mrs::testing::test_data() + " " + std::to_string(seed);
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (const auto n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  pclose(pipe);
  return out;
}

TEST(SimDeterminismTest, SameSceneAndSeedGiveBitIdenticalResultsInOneProcessAndInTwo) {
  const std::string here = testing::run_determinism_scene(mrs::testing::test_data(), 7);
  ASSERT_NE(here.find("ok=true"), std::string::npos) << here;
  ASSERT_NE(here.find("ab "), std::string::npos) << here;  // the weld happened
  EXPECT_EQ(testing::run_determinism_scene(mrs::testing::test_data(), 7), here);
  EXPECT_EQ(run_probe(7), here);
  EXPECT_EQ(run_probe(7), run_probe(7));
}

}  // namespace
}  // namespace mrs::sim
