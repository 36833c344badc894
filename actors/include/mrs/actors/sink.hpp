#pragma once

#include <functional>
#include <utility>

#include "mrs/actors/actor.hpp"

namespace mrs::actors {

/// Where to send values of type `T`, whatever the receiver's protocol: any `Address<P>` whose
/// protocol has `T` as an alternative converts to a `Sink<T>`. Lets a unit emit to "whatever
/// address it is given" (a planner, a report collector, a test probe) without knowing its type.
template <typename T>
class Sink {
 public:
  Sink() = default;
  template <typename P>
  requires detail::IsAlternative<T, P>::value Sink(
      Address<P> to)  // NOLINT(google-explicit-constructor): an address is a sink
      : send_([to = std::move(to)](T value) { return to.send(std::move(value)); }) {}

  [[nodiscard]] bool valid() const noexcept { return static_cast<bool>(send_); }
  /// Sends if connected; an unconnected sink drops (and says kStopped).
  SendStatus send(T value) const { return send_ ? send_(std::move(value)) : SendStatus::kStopped; }

 private:
  std::function<SendStatus(T)> send_;
};

}  // namespace mrs::actors
