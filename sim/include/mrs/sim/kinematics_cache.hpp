#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <shared_mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "mrs/core/kinematics.hpp"
#include "mrs/sim/robot_model.hpp"

namespace mrs::sim {

/// `core::Kinematics` for the planner: inverse kinematics against each robot's URDF, with a
/// cache of solutions so a plan that asks the same pose many times (and the next plan) pays
/// for the solver once.
///
/// Poses are quantized (0.5 mm, about 0.001 in each quaternion component) and the solver is run
/// on the quantized pose, seeded from the robot's home configuration and then from restarts
/// drawn from a generator seeded by the pose itself: an answer depends on the pose alone, never
/// on which thread asked first. Thread-safe (a shared lock for hits). A pose further from the
/// base than the sum of the chain's link lengths is refused without running the solver.
class KinematicsCache final : public core::Kinematics {
 public:
  struct Arm {
    std::shared_ptr<const RobotModel> model;
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    Eigen::VectorXd home;  ///< the IK seed; zeros when empty
  };
  explicit KinematicsCache(std::map<std::string, Arm> arms, std::uint64_t seed = 1);

  bool reachable(const std::string& robot, const Eigen::Isometry3d& tool) const override;
  double travel_time_s(const std::string& robot, const Eigen::Isometry3d& from,
                       const Eigen::Isometry3d& to) const override;
  /// Joint values putting the tool at `tool` (the cached solution), if reachable.
  [[nodiscard]] std::optional<Eigen::VectorXd> solve(const std::string& robot,
                                                     const Eigen::Isometry3d& tool) const;

 private:
  struct Key {
    std::uint32_t robot;
    std::int32_t p[3];
    std::int16_t q[4];
    friend bool operator==(const Key&, const Key&) = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept;
  };
  struct PairHash {
    std::size_t operator()(const std::pair<Key, Key>& k) const noexcept {
      return KeyHash{}(k.first) * 31 + KeyHash{}(k.second);
    }
  };
  /// The cached solution for `tool` (solved now if it was not), or null when unreachable;
  /// `key` is its cache key. The pointer stays valid as long as the cache.
  const Eigen::VectorXd* solved(const std::string& robot, const Eigen::Isometry3d& tool,
                                Key& key) const;
  struct Entry {
    std::string id;
    Arm arm;
    double reach_bound_m;  ///< no point of the chain is further from the base origin
  };

  std::vector<Entry> arms_;
  std::unordered_map<std::string, std::uint32_t> index_;  // robot id -> arms_ index
  std::uint64_t seed_;
  mutable std::shared_mutex mu_;
  mutable std::unordered_map<Key, std::optional<Eigen::VectorXd>, KeyHash> cache_;
  /// Travel times between two cached solutions.
  mutable std::unordered_map<std::pair<Key, Key>, double, PairHash> durations_;
};

}  // namespace mrs::sim
