#pragma once

#include <cstdint>
#include <string>

namespace mrs::config {

/// What `mrs generate` makes: a cell of weld stations on a grid. Each station is the case
/// study's unit (two gripper robots around a welding location, a welder behind it, two parking
/// places, a pallet), 3.5 m from the next; parts stand within the grippers' reach; some welding
/// locations are blocked by an obstacle. Operators take stations in turn and, at each, bring two
/// parts to the welding location and the composite to the pallet.
struct GenerateOptions {
  int robots = 3;
  int parts = 30;
  int operators = 1;
  std::uint64_t seed = 1;
  /// Seconds between one operator's assemblies (the weld has to be done before the composite
  /// can be taken to the pallet).
  double assembly_period_s = 60;
  /// Where the shipped robots, nets and patterns are (absolute, written into the file).
  std::string config_dir;
};

/// The scenario as YAML text; the same options give the same text.
[[nodiscard]] std::string generate_scenario(const GenerateOptions& options);

/// How many assemblies (weld + pallet) the script of `options` contains.
[[nodiscard]] int generated_assemblies(const GenerateOptions& options);

}  // namespace mrs::config
