#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "mrs/core/world_query.hpp"
#include "mrs/sim/workcell.hpp"

namespace mrs::sim {

/// An immutable picture of the workcell at one simulated instant, answering the world-query
/// interface from any thread without touching ODE. What needs the physics (which objects block
/// each location) is computed when the snapshot is taken, on the simulation's strand.
class WorldSnapshot final : public core::WorldQuery {
 public:
  /// Takes a snapshot of `w` (call on the strand that owns it); `unavailable`: the robots out
  /// of service now (the simulation's, which the workcell does not know).
  explicit WorldSnapshot(const Workcell& w, const std::set<std::string>& unavailable = {});

  [[nodiscard]] double time_s() const noexcept { return time_s_; }

  bool inside_any_workspace(const Eigen::Vector3d& point) const override;
  std::optional<std::string> welding_location_at(const Eigen::Vector3d& point) const override;
  std::vector<std::string> wireframes_at(const std::string& name) const override;
  std::vector<std::string> objects_at(const std::string& name) const override;
  bool inside_workspace(const std::string& robot, const Eigen::Vector3d& point) const override;
  bool can_reach(const std::string& robot, const Eigen::Isometry3d& pose) const override;
  std::optional<Eigen::Isometry3d> object_pose(const std::string& id) const override;
  std::optional<Eigen::Isometry3d> tool_pose(const std::string& robot) const override;
  std::optional<std::string> held_by(const std::string& robot) const override;
  std::optional<Eigen::Isometry3d> wireframe_pose(const std::string& id) const override;
  std::optional<double> welding_gap(const std::string& a, const std::string& b) const override;

  struct Robot {
    std::shared_ptr<const RobotModel> model;
    Eigen::Isometry3d base;
    Eigen::VectorXd q;
    Eigen::Isometry3d tool;
    std::optional<std::string> holding;
    bool available = true;
  };
  struct Object {
    Eigen::Isometry3d solid;
    Eigen::Isometry3d wireframe;
    Workcell::Box box;                           ///< in the object's frame
    std::vector<Eigen::Vector3d> welding_spots;  ///< in the object's frame
    std::string kind;                            ///< the scenario's, or core::kCompositeKind
    std::vector<std::string> parts;              ///< a composite: what it was welded from
  };
  /// Everything in the picture, by id (what a viewer draws).
  [[nodiscard]] const std::map<std::string, Robot>& robots() const noexcept { return robots_; }
  [[nodiscard]] const std::map<std::string, Object>& objects() const noexcept { return objects_; }

 private:
  double time_s_ = 0;
  std::map<std::string, Robot> robots_;
  std::map<std::string, Object> objects_;
  std::vector<Workcell::Location> locations_;
  std::map<std::string, std::vector<std::string>> blocking_;  // location -> objects in it
};

/// The latest snapshot, swapped in whole by the simulation and read by anyone: a WorldQuery
/// whose answers are always from one consistent instant.
class PublishedWorld final : public core::WorldQuery {
 public:
  void publish(std::shared_ptr<const WorldSnapshot> s) {
    last_s_ = s->time_s();
    if (observer_) observer_(s);
    current_.store(std::move(s));
  }
  /// Called with every snapshot published, on the publisher's thread (the simulation's strand,
  /// one call at a time): keep it short. `every_s` > 0: the simulation publishes within its
  /// turns too, whenever this much simulated time has passed since the last snapshot (a viewer
  /// or a recording at 30 Hz of simulated time when the world runs unpaced, 5 turns a second).
  /// Set before the simulation starts; not thread-safe against publish().
  void observe(std::function<void(const std::shared_ptr<const WorldSnapshot>&)> observer,
               double every_s = 0) {
    observer_ = std::move(observer);
    every_s_ = every_s;
  }
  /// Whether an observer wants a snapshot at simulated time `time_s` (the publisher's thread).
  [[nodiscard]] bool due(double time_s) const noexcept {
    return every_s_ > 0 && time_s >= last_s_ + every_s_ - 1e-9;
  }
  [[nodiscard]] std::shared_ptr<const WorldSnapshot> current() const { return current_.load(); }

  bool inside_any_workspace(const Eigen::Vector3d& p) const override {
    return current()->inside_any_workspace(p);
  }
  std::optional<std::string> welding_location_at(const Eigen::Vector3d& p) const override {
    return current()->welding_location_at(p);
  }
  std::vector<std::string> wireframes_at(const std::string& n) const override {
    return current()->wireframes_at(n);
  }
  std::vector<std::string> objects_at(const std::string& n) const override {
    return current()->objects_at(n);
  }
  bool inside_workspace(const std::string& r, const Eigen::Vector3d& p) const override {
    return current()->inside_workspace(r, p);
  }
  bool can_reach(const std::string& r, const Eigen::Isometry3d& pose) const override {
    return current()->can_reach(r, pose);
  }
  std::optional<Eigen::Isometry3d> object_pose(const std::string& id) const override {
    return current()->object_pose(id);
  }
  std::optional<Eigen::Isometry3d> tool_pose(const std::string& r) const override {
    return current()->tool_pose(r);
  }
  std::optional<std::string> held_by(const std::string& r) const override {
    return current()->held_by(r);
  }
  std::optional<Eigen::Isometry3d> wireframe_pose(const std::string& id) const override {
    return current()->wireframe_pose(id);
  }
  std::optional<double> welding_gap(const std::string& a, const std::string& b) const override {
    return current()->welding_gap(a, b);
  }

 private:
  std::atomic<std::shared_ptr<const WorldSnapshot>> current_;
  // The publisher's (the simulation strand's) own.
  std::function<void(const std::shared_ptr<const WorldSnapshot>&)> observer_;
  double every_s_ = 0;
  double last_s_ = 0;
};

}  // namespace mrs::sim
