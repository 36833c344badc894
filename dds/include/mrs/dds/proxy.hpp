#pragma once

/// The session's actor for a robot whose driver runs elsewhere: it bridges the simulation's
/// drive messages to the robot's driver over a `SessionLink` and the driver's reports back,
/// and tells the session when the driver goes or comes back (its liveliness).

#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/sink.hpp"
#include "mrs/dds/link.hpp"
#include "mrs/sim/execution.hpp"

namespace mrs::dds {

/// The driver of `robot` is alive (again), or gone and why. To the session.
struct DriverLiveliness {
  std::string robot;
  bool alive = false;
  std::string why;
};
/// Internal: a report from the link, on the proxy's strand.
struct FromDriver {
  sim::DriveReport report;
};
/// Where the twin is: sent once, before any drive message.
struct ConnectTwin {
  actors::Address<sim::SimulationProtocol> sim;
};
using ProxyProtocol = std::variant<sim::ToDriver, FromDriver, DriverLiveliness, ConnectTwin>;

class DriverProxy : public actors::Actor<ProxyProtocol> {
 public:
  /// Reports go to the twin (ConnectTwin), liveliness changes to `session`. The driver counts
  /// as alive from the start: the session waits for it before it begins.
  DriverProxy(std::string robot, std::shared_ptr<SessionLink> link,
              actors::Sink<DriverLiveliness> session);
  void on_start() override;
  void on(sim::ToDriver m);
  void on(FromDriver f);
  void on(DriverLiveliness l);
  void on(ConnectTwin c);

 private:
  std::string robot_;
  std::shared_ptr<SessionLink> link_;
  actors::Sink<DriverLiveliness> session_;
  std::optional<actors::Address<sim::SimulationProtocol>> sim_;
  bool alive_ = true;
  std::string gone_;  // why it is not alive
};

}  // namespace mrs::dds
