#pragma once

// The loaders of outside input, each as one function of its raw bytes: what the libFuzzer
// targets (fuzz_*.cpp) run, and what tests/fuzz_regression_test.cpp runs on every input a fuzzer
// once found. Each must return whatever the input, with a value or with diagnostics; a crash, a
// hang, a leak or a sanitizer report is a bug. They are defined in fuzz_targets.cpp, compiled once
// for the seven targets (each fuzz_*.cpp includes only this header).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace mrs::fuzz {

/// The name a fuzzer target is known by (`build/fuzz/bin/fuzz_<name>`, `tests/data/fuzz/<name>/`).
enum class Target { kScenario, kTaskNet, kPattern, kPnml, kUrdf, kCommandLine, kOperator };
inline constexpr Target kTargets[] = {Target::kScenario, Target::kTaskNet, Target::kPattern,
                                      Target::kPnml,     Target::kUrdf,    Target::kCommandLine,
                                      Target::kOperator};

inline const char* name(Target t) {
  switch (t) {
    case Target::kScenario:
      return "scenario";
    case Target::kTaskNet:
      return "task_net";
    case Target::kPattern:
      return "pattern";
    case Target::kPnml:
      return "pnml";
    case Target::kUrdf:
      return "urdf";
    case Target::kCommandLine:
      return "command_line";
    case Target::kOperator:
      return "operator";
  }
  return "?";
}

/// Runs target `t`'s loader on `input`.
void run(Target t, std::string_view input);

}  // namespace mrs::fuzz
