#pragma once

// The shipped case study, loaded for planner tests: the scenario (which a test may edit before
// planning), the robots' kinematics, and the workcell as the operator's script leaves it.

#include <gtest/gtest.h>

#include <functional>
#include <memory>

#include "mrs/config/scenario.hpp"
#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/sim/kinematics_cache.hpp"

namespace mrs::testing {

struct CaseStudy {
  config::Scenario scenario;
  std::unique_ptr<sim::KinematicsCache> kinematics;

  /// Loads config/scenarios/weld_cell.yaml, lets `edit` change it, builds the kinematics.
  static CaseStudy load(const std::function<void(config::Scenario&)>& edit = {}) {
    auto s = config::load_scenario(config::shipped_scenario(MRS_SOURCE_DIR));
    if (!s) {
      ADD_FAILURE() << s.error().to_string();
      return {};
    }
    CaseStudy c{std::move(*s), nullptr};
    if (edit) edit(c.scenario);
    c.kinematics = config::make_kinematics(c.scenario);
    return c;
  }

  /// The workcell after the script's drags up to `until_s`: wireframes where the operator put
  /// them, solids where they were.
  [[nodiscard]] std::shared_ptr<const core::WorkcellModel> model_at(double until_s) const {
    return config::model_after_drags(scenario, until_s);
  }

  [[nodiscard]] planner::Projection world_at(double until_s) const {
    return planner::Projection(model_at(until_s));
  }
};

}  // namespace mrs::testing
