#include "mrs/sim/kinematics_cache.hpp"

#include <cmath>
#include <limits>
#include <mutex>
#include <random>

#include "mrs/sim/execution.hpp"

namespace mrs::sim {
namespace {

constexpr double kPositionStep = 0.0005;  // m
constexpr double kRotationStep = 0.001;   // per quaternion component

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  return h;
}

}  // namespace

std::size_t KinematicsCache::KeyHash::operator()(const Key& k) const noexcept {
  std::uint64_t h = k.robot;
  for (auto v : k.p) h = mix(h, static_cast<std::uint32_t>(v));
  for (auto v : k.q) h = mix(h, static_cast<std::uint16_t>(v));
  return static_cast<std::size_t>(h);
}

KinematicsCache::KinematicsCache(std::map<std::string, Arm> arms, std::uint64_t seed)
    : seed_(seed) {
  for (auto& [id, arm] : arms) {
    if (arm.home.size() == 0)
      arm.home = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(arm.model->dof()));
    // Link lengths do not change as revolute joints turn; a prismatic joint adds its travel.
    double bound = 0;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (const auto& f : arm.model->segment_frames(arm.home)) {
      bound += (f.translation() - previous).norm();
      previous = f.translation();
    }
    for (const auto& j : arm.model->joints()) {
      if (j.prismatic) bound += std::max(std::abs(j.lower), std::abs(j.upper));
    }
    index_.emplace(id, static_cast<std::uint32_t>(arms_.size()));
    arms_.push_back({id, std::move(arm), bound});
  }
}

std::optional<Eigen::VectorXd> KinematicsCache::solve(const std::string& robot,
                                                      const Eigen::Isometry3d& tool) const {
  Key key{};
  const auto* q = solved(robot, tool, key);
  if (!q) return std::nullopt;
  return *q;
}

const Eigen::VectorXd* KinematicsCache::solved(const std::string& robot,
                                               const Eigen::Isometry3d& tool, Key& key) const {
  const auto at = index_.find(robot);
  if (at == index_.end()) return nullptr;
  const std::uint32_t index = at->second;
  const Arm& arm = arms_[index].arm;
  if ((tool.translation() - arm.base.translation()).norm() > arms_[index].reach_bound_m + 0.01) {
    return nullptr;
  }

  key = Key{};
  key.robot = index;
  for (int i = 0; i < 3; ++i) {
    key.p[i] = static_cast<std::int32_t>(std::lround(tool.translation()[i] / kPositionStep));
  }
  Eigen::Quaterniond q(tool.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double c[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 4; ++i)
    key.q[i] = static_cast<std::int16_t>(std::lround(c[i] / kRotationStep));
  // Entries are never erased, and an unordered_map's nodes stay where they are: a pointer to
  // one stays valid while others are added.
  const auto found = [](const std::optional<Eigen::VectorXd>& s) { return s ? &*s : nullptr; };
  {
    std::shared_lock lock(mu_);
    if (auto it = cache_.find(key); it != cache_.end()) return found(it->second);
  }
  // Solve for the quantized pose, so the answer is the bucket's, not the first caller's.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(key.p[0], key.p[1], key.p[2]) * kPositionStep;
  target.linear() = Eigen::Quaterniond(key.q[0] * kRotationStep, key.q[1] * kRotationStep,
                                       key.q[2] * kRotationStep, key.q[3] * kRotationStep)
                        .normalized()
                        .toRotationMatrix();
  std::mt19937_64 rng(mix(seed_, KeyHash{}(key)));
  RobotModel::IkOptions options;
  options.restarts = 12;
  auto solution = arm.model->inverse(arm.base.inverse() * target, arm.home, rng, options);
  std::unique_lock lock(mu_);
  return found(cache_.emplace(key, std::move(solution)).first->second);
}

bool KinematicsCache::reachable(const std::string& robot, const Eigen::Isometry3d& tool) const {
  Key key{};
  return solved(robot, tool, key) != nullptr;
}

double KinematicsCache::travel_time_s(const std::string& robot, const Eigen::Isometry3d& from,
                                      const Eigen::Isometry3d& to) const {
  Key ka{}, kb{};
  const auto* a = solved(robot, from, ka);
  const auto* b = solved(robot, to, kb);
  if (!a || !b) return std::numeric_limits<double>::infinity();
  {
    std::shared_lock lock(mu_);
    if (auto it = durations_.find({ka, kb}); it != durations_.end()) return it->second;
  }
  const double d = Motion(*a, *b, *arms_[ka.robot].arm.model).duration_s();
  std::unique_lock lock(mu_);
  durations_.emplace(std::pair{ka, kb}, d);
  return d;
}

}  // namespace mrs::sim
