#pragma once

// Small generated cells (`mrs generate`), loaded for planner tests: the scenario, the robots'
// kinematics, and the first assembly of each station its script builds.

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/sim/kinematics_cache.hpp"

namespace mrs::testing {

struct Cell {
  config::Scenario scenario;
  std::unique_ptr<sim::KinematicsCache> kinematics;
};

/// The cell `mrs generate --robots robots --parts parts --seed seed` writes.
inline Cell generated(int robots, int parts, std::uint64_t seed) {
  config::GenerateOptions g;
  g.robots = robots;
  g.parts = parts;
  g.seed = seed;
  g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
  auto s = config::parse_scenario(config::generate_scenario(g), "generated.yaml",
                                  std::string(MRS_SOURCE_DIR) + "/config/scenarios");
  if (!s) {
    ADD_FAILURE() << s.error().to_string();
    return {};
  }
  Cell c{std::move(*s), nullptr};
  c.kinematics = config::make_kinematics(c.scenario);
  return c;
}

/// The first assembly of each station the script builds: its two parts, and the time the
/// second one's wireframe is in place.
struct Assembly {
  std::string a, b;
  double until_s = 0;
};
inline std::vector<Assembly> first_assemblies(const config::Scenario& s) {
  std::vector<Assembly> out;
  std::set<std::string> stations;
  for (const auto& p : config::dragged_pairs(s)) {
    if (stations.insert(p.location).second) out.push_back({p.a, p.b, p.time_s});
  }
  return out;
}

}  // namespace mrs::testing
