#pragma once

/// The transport in memory: the session's link and the drivers' links of one process, for the
/// deterministic runtime (docs/dds.md). A message is handed to the receiver's handler at once,
/// on the sender's thread (the handlers send to actors). A driver can be made to die and come
/// back (`set_alive`), as a process whose liveliness lapses.

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "mrs/dds/link.hpp"

namespace mrs::dds {

class MemoryBus : public std::enable_shared_from_this<MemoryBus> {
 public:
  static std::shared_ptr<MemoryBus> make() { return std::shared_ptr<MemoryBus>(new MemoryBus); }
  /// The session's side (one per bus).
  std::shared_ptr<SessionLink> session();
  /// The side of `robot`'s driver; the driver is alive from then on.
  std::shared_ptr<DriverLink> driver(const std::string& robot);
  /// `robot`'s driver dies (messages to and from it are lost) or comes back.
  void set_alive(const std::string& robot, bool alive, const std::string& why = "");

  /// `robot`'s driver dies `after_s` seconds of simulated time into the `nth` step it is sent
  /// (1, 2, ...): its report then is lost, and the session hears that its liveliness lapsed.
  void kill_during(const std::string& robot, std::uint64_t nth, double after_s);

  struct Counts {
    std::uint64_t steps = 0, stops = 0, clocks = 0, reports = 0, joint_states = 0;
  };
  [[nodiscard]] Counts counts() const;

 private:
  MemoryBus() = default;
  class Session;
  class Driver;
  struct Robot {
    bool alive = false;
    std::uint64_t steps = 0;   // steps sent to it
    std::uint64_t die_in = 0;  // kill_during
    double die_after_s = 0;
    double step_start_s = 0;
    SessionLink::Handlers session;
    DriverLink::Handlers driver;
  };
  mutable std::mutex mu_;
  std::map<std::string, Robot> robots_;
  Counts counts_;
  double clock_s_ = 0;
};

}  // namespace mrs::dds
