#include "mrs/actors/trace.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <ostream>

namespace mrs::actors {

TraceHook ChromeTraceRecorder::hook() {
  return [this](const TraceEvent& e) { add(e); };
}

void ChromeTraceRecorder::add(const TraceEvent& event) {
  std::lock_guard lock(mu_);
  events_.push_back(event);
}

std::size_t ChromeTraceRecorder::size() const {
  std::lock_guard lock(mu_);
  return events_.size();
}

void ChromeTraceRecorder::write(std::ostream& out, const std::vector<ActorMetrics>& actors) const {
  using nlohmann::json;
  json events = json::array();
  events.push_back(
      {{"ph", "M"}, {"name", "process_name"}, {"pid", 1}, {"args", {{"name", "mrs"}}}});
  for (const auto& a : actors) {
    events.push_back({{"ph", "M"},
                      {"name", "thread_name"},
                      {"pid", 1},
                      {"tid", a.id.value()},
                      {"args", {{"name", a.name}}}});
  }
  std::lock_guard lock(mu_);
  for (const auto& e : events_) {
    // Chrome trace time is in microseconds; keep sub-microsecond precision as a fraction.
    events.push_back({{"ph", "X"},
                      {"name", std::string(e.type)},
                      {"cat", e.system ? "system" : "message"},
                      {"pid", 1},
                      {"tid", e.receiver.value()},
                      {"ts", static_cast<double>(e.time.count()) / 1000.0},
                      {"dur", static_cast<double>(e.duration.count()) / 1000.0},
                      {"args", {{"from", e.sender.value()}}}});
  }
  out << json{{"traceEvents", std::move(events)}, {"displayTimeUnit", "ms"}}.dump() << '\n';
}

void TraceDigest::mix(std::uint64_t word) noexcept {
  for (int i = 0; i < 8; ++i) {
    value_ ^= (word >> (8 * i)) & 0xffU;
    value_ *= 1099511628211ULL;
  }
}

void TraceDigest::mix(std::string_view text) noexcept {
  for (const char ch : text) {
    value_ ^= static_cast<unsigned char>(ch);
    value_ *= 1099511628211ULL;
  }
  mix(static_cast<std::uint64_t>(text.size()));
}

void TraceDigest::add(const TraceEvent& event) noexcept {
  mix(event.sender.value());
  mix(event.receiver.value());
  mix(event.type);
  mix(static_cast<std::uint64_t>(event.time.count()));
}

std::string digest_hex(std::uint64_t digest) { return fmt::format("0x{:016x}", digest); }

}  // namespace mrs::actors
