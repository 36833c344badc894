// The names of the policy's states and requests, as the protocol and the reports write them: in
// a file of their own, so that the protocol library (mrs_session_protocol) has them without the
// policy.

#include "mrs/session/policy.hpp"

namespace mrs::session {

const char* to_string(TaskState s) noexcept {
  switch (s) {
    case TaskState::kWaiting:
      return "waiting";
    case TaskState::kPlanning:
      return "planning";
    case TaskState::kAwaitingApproval:
      return "awaiting_approval";
    case TaskState::kExecuting:
      return "executing";
    case TaskState::kAwaitingOperator:
      return "awaiting_operator";
    case TaskState::kDone:
      return "done";
    case TaskState::kCancelled:
      return "cancelled";
    case TaskState::kFailed:
      return "failed";
    case TaskState::kMerged:
      return "merged";
  }
  return "?";
}

bool is_final(TaskState s) noexcept {
  return s == TaskState::kDone || s == TaskState::kCancelled || s == TaskState::kFailed ||
         s == TaskState::kMerged;
}

const char* to_string(Request::Kind k) noexcept {
  switch (k) {
    case Request::Kind::kNeedsUser:
      return "needs_user";
    case Request::Kind::kExecution:
      return "execution_failed";
    case Request::Kind::kInterrupted:
      return "interrupted";
    case Request::Kind::kApproval:
      return "approval";
  }
  return "?";
}

}  // namespace mrs::session
