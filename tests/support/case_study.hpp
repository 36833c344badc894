#pragma once

// The shipped case study (config/scenarios/weld_cell.yaml), the one loader of the tests:
// - `case_study()`: loaded once;
// - `case_study_with(edit)`: a copy, changed through the loaded structure (typed edits);
// - `case_study_variant(edits)`: the YAML text changed and parsed again, for variants that
//   must go through the loader (script lines, faults, a section the structure cannot say);
// - `CaseStudy::load(edit)`: for the planner, with the robots' kinematics and the cell as the
//   operator's script leaves it.

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "mrs/config/scenario.hpp"
#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/sim/kinematics_cache.hpp"

namespace mrs::testing {

inline std::string case_study_path() { return config::shipped_scenario(MRS_SOURCE_DIR); }

/// A whole file's text ("" and a failure when it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline const std::string& case_study_text() {
  static const std::string text = read_file(case_study_path());
  return text;
}

/// `text` with each `from` (which must occur) replaced by its `to`, in order.
inline std::string replaced(std::string text,
                            const std::vector<std::pair<std::string, std::string>>& edits) {
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "not in the text: " << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  return text;
}

inline const config::Scenario& case_study() {
  static const config::Scenario s = [] {
    auto loaded = config::load_scenario(case_study_path());
    EXPECT_TRUE(loaded) << loaded.error().to_string();
    return loaded ? std::move(*loaded) : config::Scenario{};
  }();
  return s;
}

/// The case study with `edit` applied to its loaded structure.
inline config::Scenario case_study_with(const std::function<void(config::Scenario&)>& edit) {
  config::Scenario s = case_study();
  if (edit) edit(s);
  return s;
}

/// An edit of the case study's YAML text: `from` (which must occur) becomes `to`.
struct Replace {
  std::string from, to;
};
/// YAML lines inserted after the script's last event (more events, commands, a faults section).
struct AfterScript {
  std::string yaml;
};
using TextEdit = std::variant<Replace, AfterScript>;

/// The script's last line in the shipped case study, where `AfterScript` inserts.
inline const std::string kCaseStudyScriptEnd =
    "  - {time_s: 61.0, operator: operator_1, event: release, object: metal_part_1+metal_part_2}";

/// The case study's text with `edits` applied in order (a failed edit fails the test).
inline std::string case_study_text_with(const std::vector<TextEdit>& edits) {
  std::string text = case_study_text();
  for (const auto& e : edits) {
    if (const auto* r = std::get_if<Replace>(&e)) {
      const auto at = text.find(r->from);
      EXPECT_NE(at, std::string::npos) << "not in the case study: " << r->from;
      if (at != std::string::npos) text.replace(at, r->from.size(), r->to);
    } else {
      const auto at = text.find(kCaseStudyScriptEnd);
      EXPECT_NE(at, std::string::npos) << "the case study's script end moved";
      if (at != std::string::npos)
        text.insert(at + kCaseStudyScriptEnd.size(), std::get<AfterScript>(e).yaml);
    }
  }
  return text;
}

inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  return replaced(std::move(text), {{from, to}});
}

/// YAML text parsed as a scenario in `dir` (its relative paths resolve there), by default
/// beside the shipped ones.
inline config::Scenario parse_variant(const std::string& text,
                                      const std::string& dir = std::string(MRS_SOURCE_DIR) +
                                                               "/config/scenarios") {
  auto s = config::parse_scenario(text, "variant.yaml", dir);
  EXPECT_TRUE(s) << (s ? "" : s.error().to_string());
  return s ? std::move(*s) : config::Scenario{};
}

inline config::Scenario case_study_variant(const std::vector<TextEdit>& edits) {
  return parse_variant(case_study_text_with(edits));
}

/// The case study for the planner: the scenario, the robots' kinematics, the cell over time.
struct CaseStudy {
  config::Scenario scenario;
  std::unique_ptr<sim::KinematicsCache> kinematics;

  /// The case study with `edit` applied, and its kinematics.
  static CaseStudy load(const std::function<void(config::Scenario&)>& edit = {}) {
    CaseStudy c{case_study_with(edit), nullptr};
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
