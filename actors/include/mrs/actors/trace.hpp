#pragma once

#include <cstdint>
#include <iosfwd>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "mrs/actors/types.hpp"

namespace mrs::actors {

/// Collects delivery events from a runtime's trace hook and writes them as Chrome trace-event
/// JSON (opens in Perfetto and chrome://tracing): one track per actor, one slice per delivery,
/// named by message type, with the sender in its arguments. Thread-safe.
class ChromeTraceRecorder {
 public:
  /// A hook to pass to `Runtime::set_trace_hook`; the recorder must outlive the runtime's use.
  [[nodiscard]] TraceHook hook();
  void add(const TraceEvent& event);
  [[nodiscard]] std::size_t size() const;
  /// Writes the trace; `actors` (from `Runtime::metrics()`) names the tracks.
  void write(std::ostream& out, const std::vector<ActorMetrics>& actors) const;

 private:
  mutable std::mutex mu_;
  std::vector<TraceEvent> events_;
};

/// Order-sensitive 64-bit FNV-1a digest of delivery events, for comparing two runs' traces.
class TraceDigest {
 public:
  void add(const TraceEvent& event) noexcept;
  /// Mixes in a word or a string (with its length), for events that are not deliveries.
  void mix(std::uint64_t word) noexcept;
  void mix(std::string_view text) noexcept;
  [[nodiscard]] std::uint64_t value() const noexcept { return value_; }

 private:
  std::uint64_t value_ = 14695981039346656037ULL;
};

/// `0x` and 16 hex digits.
[[nodiscard]] std::string digest_hex(std::uint64_t digest);

}  // namespace mrs::actors
