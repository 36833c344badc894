#pragma once

/// What a session leaves behind: the report (docs/report-format.md), the summary a person
/// reads, DOT files of nets, patterns and plan trees.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mrs/config/scenario.hpp"
#include "mrs/session/session.hpp"

namespace mrs::session {

/// The report (docs/report-format.md).
[[nodiscard]] nlohmann::json report_json(const RunResult& r);
/// The live session's last message (`end`): the exit code and the balance.
[[nodiscard]] nlohmann::json end_message(const RunResult& r);
/// What a person reads at the end of `mrs run`.
[[nodiscard]] std::string summary_text(const RunResult& r);
/// DOT of every task net, pattern and executed plan tree into `dir`; the paths go to `files`.
void write_dot(const config::Scenario& s, const RunResult& r, const std::string& dir,
               std::vector<std::string>& files);

}  // namespace mrs::session
