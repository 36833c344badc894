#pragma once

/// What travels in a mailbox: the envelopes of user and system messages, the reply address of a
/// request, and the thread's current cell. Internal to the runtime (actor.hpp's users never name
/// these).

#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "mrs/actors/detail/type_name.hpp"
#include "mrs/actors/fwd.hpp"
#include "mrs/actors/types.hpp"

namespace mrs::actors {

namespace detail {

template <typename T, typename Variant>
struct IsAlternative : std::false_type {};
template <typename T, typename... Ts>
struct IsAlternative<T, std::variant<Ts...>> : std::bool_constant<(std::is_same_v<T, Ts> || ...)> {
};

/// A reply value in transit, type-erased so that one system-message type carries every reply.
struct Box {
  virtual ~Box() = default;
};
template <typename T>
struct TypedBox final : Box {
  explicit TypedBox(T v) : value(std::move(v)) {}
  T value;
};

/// Where a request's reply goes: the requesting actor's cell and the request's number there.
struct ReplyTo {
  std::shared_ptr<CellBase> requester;
  std::uint64_t request_id = 0;
};

struct SysStart {};
struct SysReply {
  std::uint64_t request_id = 0;
  std::unique_ptr<Box> payload;
  std::optional<ActorError> error;
};
struct SysTimer {
  std::uint64_t timer_id = 0;
};
struct SysDown {
  ActorId who;
  std::string reason;
};
struct SysMonitor {
  std::shared_ptr<CellBase> watcher;
};
struct SysChildFailed {
  ActorId child;
  std::string what;
};
struct SysRestart {};
struct SysStop {
  std::string reason;
};

/// Control traffic between cells and the runtime. Never counted against a mailbox bound and never
/// dropped while the receiver runs.
using SystemMessage = std::variant<SysStart, SysReply, SysTimer, SysDown, SysMonitor,
                                   SysChildFailed, SysRestart, SysStop>;

struct SystemEnvelope {
  ActorId sender;
  SystemMessage msg;
};

template <typename P>
struct Envelope {
  ActorId sender;
  P msg;
  std::optional<ReplyTo> reply_to;
};

/// A user message taken out of a mailbox by the deterministic runtime (to deliver it, hold it back
/// or drop it), with the receiver's protocol erased.
struct ErasedEnvelope {
  virtual ~ErasedEnvelope() = default;
  [[nodiscard]] virtual ActorId sender() const = 0;
  [[nodiscard]] virtual std::string_view type() const = 0;
};
template <typename P>
struct TypedErasedEnvelope final : ErasedEnvelope {
  explicit TypedErasedEnvelope(Envelope<P> e) : env(std::move(e)) {}
  [[nodiscard]] ActorId sender() const override { return env.sender; }
  [[nodiscard]] std::string_view type() const override {
    return std::visit([](const auto& m) { return type_name<std::decay_t<decltype(m)>>(); },
                      env.msg);
  }
  Envelope<P> env;
};

/// Per-runtime data a cell carries (the thread-pool runtime keeps the cell's strand here).
struct RuntimeSlot {
  virtual ~RuntimeSlot() = default;
};

/// A runtime's handle on an armed timer; meaning is private to the runtime that armed it.
struct TimerToken {
  std::shared_ptr<void> handle;
  std::uint64_t key = 0;
};

/// The cell whose handler runs on this thread right now, or null outside any handler.
inline thread_local CellBase* tl_current_cell = nullptr;

class CurrentCellScope {
 public:
  explicit CurrentCellScope(CellBase* c) noexcept : prev_(tl_current_cell) { tl_current_cell = c; }
  ~CurrentCellScope() { tl_current_cell = prev_; }
  CurrentCellScope(const CurrentCellScope&) = delete;
  CurrentCellScope& operator=(const CurrentCellScope&) = delete;

 private:
  CellBase* prev_;
};

}  // namespace detail

}  // namespace mrs::actors
