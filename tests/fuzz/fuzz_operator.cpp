// libFuzzer target: the operator protocol's JSON Lines reader (fuzz_targets.hpp). Run by
// scripts/fuzz.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mrs::fuzz::run(mrs::fuzz::Target::kOperator, {reinterpret_cast<const char*>(data), size});
  return 0;
}
