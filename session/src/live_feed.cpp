// Taking a live operator's messages as they come (cell.hpp).

#include <spdlog/spdlog.h>

#include <limits>

#include "cell.hpp"

namespace mrs::session {

void play_live(Cell& c) {
  // Time runs while anything moves; each message is taken as it comes (on the deterministic
  // runtime, with the runtime idle after each, so a recorded session replays the same). Faults
  // at time 0 are the cell's state at the start; the rest of the script is not played.
  std::size_t timed_faults = 0;
  for (const auto& fault : c.s.faults) {
    if (fault.time_s == 0) {
      apply_fault(fault, c.wiring->sim, 0);
    } else {
      ++timed_faults;
    }
  }
  if (!c.s.script.empty() || !c.s.commands.empty() || timed_faults > 0) {
    spdlog::warn(
        "a live operator: the scenario's {} script event(s), {} command(s) and {} timed "
        "fault(s) are not played",
        c.s.script.size(), c.s.commands.size(), timed_faults);
  }
  c.wiring->sim.send(sim::RunUntil{std::numeric_limits<double>::infinity()});
  c.settle(0);
  while (auto item = c.o.live->next()) {
    if (item->error) {
      ++c.state_errors;
      if (c.o.output) c.o.output(error_message(*item->error, item->line));
      continue;
    }
    c.to_session(std::move(*item->message));
    if (c.det) c.det->run_until_idle();
  }
}

}  // namespace mrs::session
