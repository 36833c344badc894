#pragma once

/// The operator protocol as JSON Lines (`mrs run --operator jsonl`): one message per line on
/// an input stream, the session's messages one per line on an output stream.

#include <iosfwd>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "mrs/session/session.hpp"

namespace mrs::session {

/// Reads messages from `in`, a line at a time. A line over kMaxMessageBytes is skipped to its
/// end and yields an error, as does a line that is not a valid message; empty lines are
/// ignored. The operator of messages that name none is the one of the last `hello`
/// ("operator_1" before any).
class JsonlSource final : public OperatorSource {
 public:
  explicit JsonlSource(std::istream& in) : in_(in) {}
  std::optional<Item> next() override;

 private:
  std::istream& in_;
  std::uint64_t line_ = 0;
  std::string operator_ = "operator_1";
};

/// Writes each message as one line to `out`, whole, from any thread.
class JsonlOutput {
 public:
  explicit JsonlOutput(std::ostream& out) : out_(out) {}
  void operator()(const nlohmann::json& j);

 private:
  std::ostream& out_;
  std::mutex mu_;
};

}  // namespace mrs::session
