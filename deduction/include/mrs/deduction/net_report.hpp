#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "mrs/deduction/deadlock.hpp"
#include "mrs/deduction/pt_net.hpp"
#include "mrs/deduction/reachability.hpp"

namespace mrs::deduction {

/// The `mrs nets check --json` object: `states`, `edges`, `max_tokens_in_place`,
/// `max_tokens_per_marking`, `deadlock`, `deadlock_witness` (transition ids), `dead_transitions`
/// (ids), `quasi_live`, `live`, `one_safe`, `complete`, and the net's size.
[[nodiscard]] nlohmann::json reachability_json(const PtNet& net, const ReachabilityReport& r);

/// The same for a person: a few lines, saying plainly when the exploration is incomplete.
[[nodiscard]] std::string reachability_text(const PtNet& net, const ReachabilityReport& r);

/// The `mrs nets check --deadlock --json` object: `question` ("deadlock"), `search`
/// ("stubborn_sets" or "full"), `exact` (whether a complete search's answer is a proof: true for
/// both searches), `complete`, `states` and `edges` of the graph searched, `deadlock`,
/// `deadlock_witness` (transition ids), and the net's size.
[[nodiscard]] nlohmann::json deadlock_json(const PtNet& net, const DeadlockReport& r);

/// The same for a person, saying which search answered and that it is exact for deadlocks.
[[nodiscard]] std::string deadlock_text(const PtNet& net, const DeadlockReport& r);

}  // namespace mrs::deduction
