// The server's counters as JSON (the report's "serve") and as Prometheus text (/metrics).

#include <fmt/format.h>

#include <string>
#include <utility>

#include "mrs/serve/server.hpp"

namespace mrs::serve {

nlohmann::json to_json(const ServerCounters& c) {
  return {{"connections_total", c.connections_total},
          {"connections_open", c.connections_open},
          {"connections_refused", c.connections_refused},
          {"frames_in", c.frames_in},
          {"messages_forwarded", c.messages_forwarded},
          {"frames_rejected",
           {{"invalid", c.rejected_invalid},
            {"binary", c.rejected_binary},
            {"too_big", c.rejected_too_big},
            {"rate", c.rejected_rate},
            {"watch_only", c.rejected_watch_only},
            {"ending", c.rejected_ending},
            {"busy", c.rejected_busy}}},
          {"connections_closed",
           {{"bad_frames", c.closed_bad_frames},
            {"too_slow", c.closed_too_slow},
            {"too_big", c.closed_too_big}}},
          {"messages_out", c.messages_out},
          {"state_frames_sent", c.state_frames_sent},
          {"state_frames_skipped", c.state_frames_skipped},
          {"http_requests", c.http_requests},
          {"http_not_found", c.http_not_found},
          {"http_bad", c.http_bad}};
}

std::string metrics_text(const ServerCounters& c) {
  std::string out;
  auto counter = [&](const char* name, const char* help, std::uint64_t v, const char* labels = "") {
    out += fmt::format("# HELP {} {}\n# TYPE {} counter\n{}{} {}\n", name, help, name, name, labels,
                       v);
  };
  auto gauge = [&](const char* name, const char* help, std::uint64_t v) {
    out += fmt::format("# HELP {} {}\n# TYPE {} gauge\n{} {}\n", name, help, name, name, v);
  };
  gauge("mrs_serve_connections_open", "WebSocket connections open now.", c.connections_open);
  counter("mrs_serve_connections_total", "WebSocket connections accepted.", c.connections_total);
  counter("mrs_serve_connections_refused_total", "WebSocket connections refused (limit).",
          c.connections_refused);
  counter("mrs_serve_frames_in_total", "Frames received from clients.", c.frames_in);
  counter("mrs_serve_messages_forwarded_total", "Client messages passed to the session.",
          c.messages_forwarded);
  out += "# HELP mrs_serve_frames_rejected_total Frames refused with an error, by reason.\n";
  out += "# TYPE mrs_serve_frames_rejected_total counter\n";
  for (const auto& [reason, v] : {std::pair{"invalid", c.rejected_invalid},
                                  {"binary", c.rejected_binary},
                                  {"too_big", c.rejected_too_big},
                                  {"rate", c.rejected_rate},
                                  {"watch_only", c.rejected_watch_only},
                                  {"ending", c.rejected_ending},
                                  {"busy", c.rejected_busy}})
    out += fmt::format("mrs_serve_frames_rejected_total{{reason=\"{}\"}} {}\n", reason, v);
  out += "# HELP mrs_serve_connections_closed_total Connections the server closed, by reason.\n";
  out += "# TYPE mrs_serve_connections_closed_total counter\n";
  for (const auto& [reason, v] : {std::pair{"bad_frames", c.closed_bad_frames},
                                  {"too_slow", c.closed_too_slow},
                                  {"too_big", c.closed_too_big}})
    out += fmt::format("mrs_serve_connections_closed_total{{reason=\"{}\"}} {}\n", reason, v);
  counter("mrs_serve_messages_out_total", "Session messages written to clients.", c.messages_out);
  counter("mrs_serve_state_frames_sent_total", "State frames written to clients.",
          c.state_frames_sent);
  counter("mrs_serve_state_frames_skipped_total",
          "State frames replaced by a newer one before a slow client could take them.",
          c.state_frames_skipped);
  counter("mrs_serve_http_requests_total", "HTTP requests.", c.http_requests);
  counter("mrs_serve_http_not_found_total", "HTTP requests for nothing served.", c.http_not_found);
  counter("mrs_serve_http_bad_total", "HTTP requests refused as malformed or not allowed.",
          c.http_bad);
  return out;
}

}  // namespace mrs::serve
