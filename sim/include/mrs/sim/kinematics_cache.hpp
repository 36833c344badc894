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
/// A pose is asked relative to the robot's base and quantized there (0.1 um, 1e-7 in each
/// quaternion component), and the solver runs on the quantized relative pose: an answer
/// depends on where the tool is relative to the robot alone, never on where the robot stands
/// or on which thread asked first. Of several configurations, the one nearest the robot's home
/// configuration is taken (so the poses of one motion keep one arm configuration). Arms of the
/// closed form (RobotModel::IkSolver) answer exactly; for the others the numerical solver's
/// restarts are drawn from a generator seeded by the relative pose and the run's seed.
/// Thread-safe (a shared lock for hits). A pose outside the arm's reach bounds is refused
/// without running the solver (a proof too).
class KinematicsCache final : public core::Kinematics {
 public:
  struct Arm {
    std::shared_ptr<const RobotModel> model;
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    Eigen::VectorXd home;  ///< the IK seed; zeros when empty
  };
  explicit KinematicsCache(std::map<std::string, Arm> arms, std::uint64_t seed = 1);

  bool reachable(const std::string& robot, const Eigen::Isometry3d& tool) const override;
  Reach reach(const std::string& robot, const Eigen::Isometry3d& tool) const override;
  /// Why `tool` is not reached (the proof, or what the numerical solver tried); empty when it is.
  [[nodiscard]] std::string why_not(const std::string& robot,
                                    const Eigen::Isometry3d& tool) const override;
  /// The numerical solver's restarts per pose (the closed form needs none).
  static constexpr int kNumericalRestarts = 60;
  double travel_time_s(const std::string& robot, const Eigen::Isometry3d& from,
                       const Eigen::Isometry3d& to) const override;
  /// Joint values putting the tool at `tool` (the cached solution), if reachable.
  [[nodiscard]] std::optional<Eigen::VectorXd> solve(const std::string& robot,
                                                     const Eigen::Isometry3d& tool) const;
  std::optional<Eigen::VectorXd> joints(const std::string& robot,
                                        const Eigen::Isometry3d& tool) const override {
    return solve(robot, tool);
  }
  /// The bases are closer than the two arms' reach plus their links' radius and the clearance.
  bool arms_may_meet(const std::string& a, const std::string& b) const override;
  /// The links are the simulation's capsules (Workcell::arm_capsules) in the configurations this
  /// cache solves for; a motion is sampled so that no point of the arm moves more than
  /// kSweepStepM between two samples, and arms meet closer than kArmClearanceM (which covers
  /// what lies between samples).
  std::optional<core::ArmContact> arms_meet(const std::string& a, const Eigen::Isometry3d& a_from,
                                            const Eigen::Isometry3d& a_to, const std::string& b,
                                            const Eigen::Isometry3d& b_from,
                                            const Eigen::Isometry3d& b_to) const override;
  std::shared_ptr<const core::ArmSweep> arm_sweep(const std::string& robot,
                                                  const Eigen::Isometry3d& from,
                                                  const Eigen::Isometry3d& to) const override;
  std::optional<core::ArmContact> arms_meet(const core::ArmSweep& a,
                                            const core::ArmSweep& b) const override;
  static constexpr double kSweepStepM = 0.01;
  static constexpr double kArmClearanceM = 0.01;

 private:
  struct Key {
    std::uint32_t robot;
    std::int32_t p[3];
    std::int32_t q[4];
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
  struct Solved {
    std::optional<Eigen::VectorXd> q;
    Reach reach = Reach::kNotFound;
    std::string why;
  };
  /// The cached answer for `tool` (solved now if it was not); `key` is its cache key. The
  /// pointer stays valid as long as the cache. Null for an unknown robot.
  const Solved* answer(const std::string& robot, const Eigen::Isometry3d& tool, Key& key) const;
  /// The cached solution, or null when not reached.
  const Eigen::VectorXd* solved(const std::string& robot, const Eigen::Isometry3d& tool,
                                Key& key) const {
    const Solved* s = answer(robot, tool, key);
    return s && s->q ? &*s->q : nullptr;
  }
  struct LinkCapsule {
    int segment;
    double radius_m;
    std::string name;
  };
  struct Entry {
    std::string id;
    Arm arm;
    double reach_bound_m;            ///< no point of the chain is further from the base origin
    std::vector<LinkCapsule> links;  ///< the capsules that can touch another arm
    std::vector<double> levers;      ///< per joint: the chain's length past it
  };
  /// An arm's capsules (world frame) at the samples of a motion, with bounding boxes.
  struct Sample {
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> capsules;  // as Entry::links
    Eigen::AlignedBox3d box;
  };
  struct Sweep final : core::ArmSweep {
    std::pair<Key, Key> key;
    std::vector<Sample> samples;
    Eigen::AlignedBox3d box;
  };
  static constexpr double kLinkRadiusBound = 0.05;  ///< no capsule is thicker (Workcell)
  static constexpr std::size_t kMaxSweeps = 50000;  ///< then the sweeps are forgotten
  struct SweepHash {
    std::size_t operator()(const std::pair<Key, Key>& k) const noexcept {
      return KeyHash{}(k.first) * 31 + KeyHash{}(k.second);
    }
  };
  using MeetKey = std::pair<std::pair<Key, Key>, std::pair<Key, Key>>;
  struct MeetHash {
    std::size_t operator()(const MeetKey& k) const noexcept {
      return SweepHash{}(k.first) * 131 + SweepHash{}(k.second);
    }
  };
  std::shared_ptr<const Sweep> sweep(const std::string& robot, const Eigen::Isometry3d& from,
                                     const Eigen::Isometry3d& to, std::pair<Key, Key>& key) const;
  std::optional<core::ArmContact> meet(const Sweep& a, const Sweep& b) const;

  std::vector<Entry> arms_;
  std::unordered_map<std::string, std::uint32_t> index_;  // robot id -> arms_ index
  std::uint64_t seed_;
  mutable std::shared_mutex mu_;
  mutable std::unordered_map<Key, Solved, KeyHash> cache_;
  /// Travel times between two cached solutions.
  mutable std::unordered_map<std::pair<Key, Key>, double, PairHash> durations_;
  mutable std::unordered_map<std::pair<Key, Key>, std::shared_ptr<const Sweep>, SweepHash> sweeps_;
  mutable std::unordered_map<MeetKey, std::optional<core::ArmContact>, MeetHash> meets_;
};

}  // namespace mrs::sim
