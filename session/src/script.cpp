// Playing the scenario's script: its physical events, timed commands and faults, each at its
// time (cell.hpp).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "cell.hpp"

namespace mrs::session {

void apply_fault(const config::FaultEvent& fault,
                 const actors::Address<sim::SimulationProtocol>& sim, double t) {
  if (fault.kind == "moved_by_hand") {
    spdlog::warn("t={:.1f}s fault: {} is moved by hand", t, fault.object);
    sim.send(sim::MoveByHand{fault.object, fault.to});
  } else if (fault.kind == "grasp_fails") {
    spdlog::info("t={:.1f}s fault armed: the next grasp of {} fails", t, fault.object);
    sim.send(sim::InjectFault{"", 0, fault.object});
  } else if (fault.after_steps > 0) {
    spdlog::info("fault armed: {} becomes unavailable after {} completed steps", fault.robot,
                 fault.after_steps);
    sim.send(sim::InjectFault{fault.robot, fault.after_steps, ""});
  } else {
    spdlog::warn("t={:.1f}s fault: {} becomes unavailable", t, fault.robot);
    sim.send(sim::SetAvailable{fault.robot, false});
  }
}

void play_script(Cell& c) {
  const auto& s = c.s;
  const auto& script = s.script;
  std::vector<const config::ScriptCommand*> timed;
  for (const auto& cmd : s.commands) {
    if (cmd.time_s) timed.push_back(&cmd);
  }
  std::size_t i = 0, f = 0, k = 0;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  while (i < script.size() || f < s.faults.size() || k < timed.size()) {
    const double t = std::min({i < script.size() ? script[i].time_s : kNone,
                               f < s.faults.size() ? s.faults[f].time_s : kNone,
                               k < timed.size() ? *timed[k]->time_s : kNone});
    c.run_until(t);
    for (; f < s.faults.size() && s.faults[f].time_s == t; ++f) {
      apply_fault(s.faults[f], c.wiring->sim, t);
      c.settle(t);
    }
    for (; k < timed.size() && *timed[k]->time_s == t; ++k) {
      spdlog::info("t={:.1f}s {}: {}", t, timed[k]->command.operator_id,
                   core::to_string(timed[k]->command.kind()));
      c.to_session(timed[k]->command);
      if (!c.o.bursts) c.settle(t);
    }
    for (; i < script.size() && script[i].time_s == t; ++i) {
      c.to_session(OperatorEvent{script[i], "", false});
      if (!c.o.bursts) c.settle(t);
    }
    c.settle(t);
  }
}

}  // namespace mrs::session
