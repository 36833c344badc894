// Every input kept under tests/data/fuzz/<target>/ (seeds, and the inputs fuzzers once found to
// crash, leak or trip a sanitizer) goes through its loader in the ordinary sanitizer build, so a
// bug the fuzzers found stays fixed. The fuzzers themselves run in `make fuzz` (scripts/fuzz).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "fuzz/fuzz_targets.hpp"
#include "test_data.hpp"

namespace mrs::fuzz {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressionTest, EveryKeptInputReturnsFromItsLoader) {
  std::size_t inputs = 0;
  for (const Target t : kTargets) {
    const fs::path dir = fs::path(mrs::testing::test_data()) / "fuzz" / name(t);
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string input{std::istreambuf_iterator<char>(in), {}};
      SCOPED_TRACE(entry.path().string());
      run(t, input);  // a crash or a sanitizer report ends the test
      ++inputs;
    }
  }
  EXPECT_GE(inputs, 1U);
}

}  // namespace
}  // namespace mrs::fuzz
