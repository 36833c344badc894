#pragma once

/// The operator protocol, version 1 (docs/operator-protocol.md): JSON messages between a live
/// session and its operators. `mrs run --operator jsonl` carries them as JSON Lines on standard
/// input and output; the browser front end carries the same messages over WebSocket.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "mrs/config/scenario.hpp"
#include "mrs/core/events.hpp"
#include "mrs/core/result.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/session/policy.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::session {

inline constexpr int kProtocolVersion = 1;
/// A message longer than this is refused whole (the line is read no further than needed).
inline constexpr std::size_t kMaxMessageBytes = std::size_t{64} * 1024;
/// Names, refs and other strings in a message.
inline constexpr std::size_t kMaxStringBytes = 256;

/// `hello`: who the operator is and how its plans are handled.
struct Hello {
  int version = kProtocolVersion;
  std::string operator_id;
  std::optional<bool> approval;
  std::string ref;
};
/// `select`, `drag`, `release`: a physical event (time_s < 0: now).
struct OperatorEvent {
  config::ScriptEvent event;
  std::string ref;
  /// Taken in by deduction's admission control where it entered the session (the session loop):
  /// its place is given back once deduction has handled or rejected it.
  bool admitted = false;
};
/// `state`: the operator asks for the scene as it is now.
struct StateQuery {
  std::string ref;
};
/// `move_by_hand`: someone moved an object in the real cell (the obstacle out of the way, a
/// part brought): its solid goes there (its box centre), as the `moved_by_hand` fault does.
struct MoveByHand {
  std::string object;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::string operator_id;
  std::string ref;
};
using OperatorMessage =
    std::variant<Hello, OperatorEvent, core::OperatorCommand, StateQuery, MoveByHand>;

/// A message the session could not take, and why (for an `error` reply).
struct ProtocolError {
  std::string message;
  std::string ref;  ///< the message's ref, when it could be read
};

/// Parses one message. `default_operator` names the sender when the message does not (the
/// connection's operator, from its hello). Every field is checked: unknown types and fields,
/// wrong types, strings over kMaxStringBytes and messages over kMaxMessageBytes are errors.
[[nodiscard]] core::Result<OperatorMessage, ProtocolError> parse_message(
    std::string_view text, const std::string& default_operator);

// ---- to the operator

[[nodiscard]] nlohmann::json error_message(const ProtocolError& e, std::uint64_t line = 0);
[[nodiscard]] nlohmann::json reply_message(const CommandReply& r);
[[nodiscard]] nlohmann::json task_message(const TaskNotice& n, double time_s);
[[nodiscard]] nlohmann::json plan_message(const TaskRun& run, std::uint64_t task);
[[nodiscard]] nlohmann::json execution_message(const TaskRun& run, std::uint64_t task);
[[nodiscard]] nlohmann::json request_json(const Request& r);
[[nodiscard]] nlohmann::json request_opened_message(const Request& r);
[[nodiscard]] nlohmann::json request_closed_message(const RequestClosed& c, double time_s);
[[nodiscard]] nlohmann::json rejected_message(const core::RejectedEvent& e);
/// Where a page fetches mesh file `mesh` of the URDF `urdf` (a robot's, as the scenario names
/// it): `files/PATH`, PATH the file's path under the scenario file's folder, which `mrs serve`
/// serves (scenario_file). Nothing for a mesh elsewhere, named by a scheme other than
/// `file://` (`package://`), not STL or COLLADA, or with a character outside [A-Za-z0-9._/-].
[[nodiscard]] std::optional<std::string> mesh_url(const config::Scenario& s,
                                                  const std::string& urdf, const std::string& mesh);
/// The file `rel` (a `files/` path without its prefix) names under the scenario file's folder,
/// if a page may fetch it: an STL or COLLADA file there, by a path of [A-Za-z0-9._/-] without
/// "..", that stays in the folder once links are followed. Nothing for any other.
[[nodiscard]] std::optional<std::filesystem::path> scenario_file(const config::Scenario& s,
                                                                 std::string_view rel);
/// `object_state`: where an object is in its task net now (deduction's trace).
[[nodiscard]] nlohmann::json object_state_message(const core::ObjectTaskState& s);
[[nodiscard]] nlohmann::json step_message(const sim::StepDone& d, std::uint64_t task);
/// A robot's driver (docs/dds.md) is gone, and the robot unavailable, or back and available.
[[nodiscard]] nlohmann::json driver_message(const std::string& robot, bool alive,
                                            const std::string& why, double time_s);
/// A physical event the session sent to deduction (every operator sees every drag).
[[nodiscard]] nlohmann::json event_message(const core::PhysicalEvent& e, const std::string& ref);
/// The moving parts of the cell at one instant: each robot's joint values, tool and what it
/// holds, each object's solid and wireframe poses and box (`state`, up to 30 a second).
[[nodiscard]] nlohmann::json state_frame(const sim::WorldSnapshot& w);
/// The cell as it is (`welcome` after a hello, `scene` for a state query): robots (each one's
/// availability as the simulation has it now), objects with their solids and wireframes,
/// locations.
[[nodiscard]] nlohmann::json scene_message(const config::Scenario& s,
                                           const sim::ReadCell::Reply& now, double time_s,
                                           const char* type);

}  // namespace mrs::session
