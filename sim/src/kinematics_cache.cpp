#include "mrs/sim/kinematics_cache.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <typeinfo>

#include <fmt/format.h>

#include "mrs/sim/execution.hpp"
#include "mrs/sim/workcell.hpp"
#include "segment_distance.hpp"

namespace mrs::sim {
namespace {

constexpr double kPositionStep = 1e-7;  // m
constexpr double kRotationStep = 1e-7;  // per quaternion component

/// std::lround's rounding (halves away from zero) without the library call; |x| stays far
/// below 2^31 for any pose in a cell.
double round_half_away(double x) { return x < 0 ? -std::floor(-x + 0.5) : std::floor(x + 0.5); }

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  return h;
}

bool boxes_meet(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b, double margin) {
  return (a.min().array() <= b.max().array() + margin).all() &&
         (b.min().array() <= a.max().array() + margin).all();
}

}  // namespace

std::size_t KinematicsCache::KeyHash::operator()(const Key& k) const noexcept {
  std::uint64_t h = k.robot;
  for (auto v : k.p) h = mix(h, static_cast<std::uint32_t>(v));
  for (auto v : k.q) h = mix(h, static_cast<std::uint32_t>(v));
  return static_cast<std::size_t>(h);
}

KinematicsCache::KinematicsCache(std::map<std::string, Arm> arms, std::uint64_t seed)
    : seed_(seed) {
  for (auto& [id, arm] : arms) {
    if (arm.home.size() == 0)
      arm.home = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(arm.model->dof()));
    // No point of the chain is further from the base origin than the first joint's frame plus
    // the arm's outer reach bound (RobotModel::reach_bounds).
    const auto& reach = arm.model->reach_bounds();
    const double bound = reach.centre.norm() + reach.outer_m;
    // The links the simulation can see touch (its capsules, the tool's left out: it may touch
    // what it works on), and how far a point of the arm can move per radian of each joint.
    std::vector<LinkCapsule> links;
    const auto names = arm.model->segment_names();
    const auto capsules = Workcell::arm_capsules(*arm.model);
    for (const auto& c : capsules) {
      if (c.segment + 1 == names.size()) continue;
      links.push_back({static_cast<int>(c.segment), c.radius_m, names[c.segment]});
    }
    std::vector<double> levers;
    {
      const auto frames = arm.model->segment_frames(arm.home);
      const auto segments = arm.model->segments();
      double tail = 0;
      Eigen::Vector3d next = frames.back().translation();
      for (std::size_t i = frames.size(); i-- > 0;) {
        const Eigen::Vector3d here = i == 0 ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                                            : Eigen::Vector3d(frames[i - 1].translation());
        tail += (next - here).norm();
        next = here;
        if (segments[i].joint != RobotModel::Segment::Joint::kFixed) levers.push_back(tail);
      }
      std::reverse(levers.begin(), levers.end());
    }
    index_.emplace(id, static_cast<std::uint32_t>(arms_.size()));
    arms_.push_back({id, std::move(arm), bound, std::move(links), std::move(levers)});
  }
}

bool KinematicsCache::arms_may_meet(const std::string& a, const std::string& b) const {
  const auto ia = index_.find(a), ib = index_.find(b);
  if (ia == index_.end() || ib == index_.end() || ia->second == ib->second) return false;
  const Entry& ea = arms_[ia->second];
  const Entry& eb = arms_[ib->second];
  if (ea.links.empty() || eb.links.empty()) return false;
  const double d = (ea.arm.base.translation() - eb.arm.base.translation()).norm();
  return d <= ea.reach_bound_m + eb.reach_bound_m + 2 * kLinkRadiusBound + kArmClearanceM;
}

std::shared_ptr<const KinematicsCache::Sweep> KinematicsCache::sweep(
    const std::string& robot, const Eigen::Isometry3d& from, const Eigen::Isometry3d& to,
    std::pair<Key, Key>& key) const {
  const auto* qa = solved(robot, from, key.first);
  const auto* qb = solved(robot, to, key.second);
  if (!qa || !qb) return nullptr;
  {
    std::shared_lock lock(mu_);
    if (auto it = sweeps_.find(key); it != sweeps_.end()) return it->second;
  }
  const Entry& e = arms_[key.first.robot];
  // Samples close enough that no point of the arm moves more than kSweepStepM between two.
  double travel = 0;
  for (Eigen::Index j = 0; j < qa->size(); ++j)
    travel += std::abs((*qb)[j] - (*qa)[j]) * e.levers[static_cast<std::size_t>(j)];
  const int n = std::max(1, static_cast<int>(std::ceil(travel / kSweepStepM)));
  auto out = std::make_shared<Sweep>();
  out->key = key;
  out->samples.reserve(static_cast<std::size_t>(n) + 1);
  std::vector<Eigen::Vector3d> origins;
  for (int i = 0; i <= n; ++i) {
    const Eigen::VectorXd q = *qa + (*qb - *qa) * (static_cast<double>(i) / n);
    // The frames' origins in the world, as Workcell::place_arm places the capsules.
    (void)e.arm.model->segment_origins(e.arm.base, q, origins);
    Sample sample;
    sample.capsules.reserve(e.links.size());
    for (const auto& l : e.links) {
      const auto seg = static_cast<std::size_t>(l.segment);
      const Eigen::Vector3d& a = seg == 0 ? e.arm.base.translation() : origins[seg - 1];
      const Eigen::Vector3d& b = origins[seg];
      // The Workcell's capsule: centred between the frames, its cylinder as long as the link
      // less a radius at each end (at least 1 mm), so its caps end at the frames.
      const Eigen::Vector3d mid = (a + b) / 2;
      const Eigen::Vector3d axis = (b - a).normalized();
      const double half = std::max((b - a).norm() - 2 * l.radius_m, 1e-3) / 2;
      sample.capsules.emplace_back(mid - axis * half, mid + axis * half);
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(l.radius_m);
      sample.box.extend(a.cwiseMin(b) - r);  // both ends, a radius around each
      sample.box.extend(a.cwiseMax(b) + r);
    }
    out->box.extend(sample.box);
    out->samples.push_back(std::move(sample));
    if (qa->isApprox(*qb, 0)) break;  // standing: one configuration
  }
  std::unique_lock lock(mu_);
  if (sweeps_.size() > kMaxSweeps) {
    sweeps_.clear();
    meets_.clear();
  }
  return sweeps_.emplace(key, std::move(out)).first->second;
}

std::optional<core::ArmContact> KinematicsCache::arms_meet(
    const std::string& a, const Eigen::Isometry3d& a_from, const Eigen::Isometry3d& a_to,
    const std::string& b, const Eigen::Isometry3d& b_from, const Eigen::Isometry3d& b_to) const {
  if (!arms_may_meet(a, b)) return std::nullopt;
  std::pair<Key, Key> ka{}, kb{};
  const auto sa = sweep(a, a_from, a_to, ka);
  const auto sb = sweep(b, b_from, b_to, kb);
  if (!sa || !sb) return std::nullopt;  // an unreachable pose: the planner's checks say so
  return meet(*sa, *sb);
}

std::shared_ptr<const core::ArmSweep> KinematicsCache::arm_sweep(
    const std::string& robot, const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) const {
  std::pair<Key, Key> key{};
  return sweep(robot, from, to, key);
}

std::optional<core::ArmContact> KinematicsCache::arms_meet(const core::ArmSweep& a,
                                                           const core::ArmSweep& b) const {
  // Sweeps come from arm_sweep() of this cache (the planner asks the kinematics it was given).
  // (Sweep is final: a type check is all a cast needs, and cheaper than dynamic_cast.)
  if (typeid(a) != typeid(Sweep) || typeid(b) != typeid(Sweep)) return std::nullopt;
  const auto* sa = static_cast<const Sweep*>(&a);
  const auto* sb = static_cast<const Sweep*>(&b);
  if (sa->key.first.robot == sb->key.first.robot) return std::nullopt;
  return meet(*sa, *sb);
}

std::optional<core::ArmContact> KinematicsCache::meet(const Sweep& a, const Sweep& b) const {
  const Sweep* sa = &a;
  const Sweep* sb = &b;
  // Far apart (most pairs): no lookup at all.
  if (!boxes_meet(sa->box, sb->box, kArmClearanceM)) return std::nullopt;
  const auto& ka = sa->key;
  const auto& kb = sb->key;
  const MeetKey key{ka, kb};
  {
    std::shared_lock lock(mu_);
    if (auto it = meets_.find(key); it != meets_.end()) return it->second;
  }
  std::optional<core::ArmContact> found;
  const Entry& ea = arms_[ka.first.robot];
  const Entry& eb = arms_[kb.first.robot];
  // Only the samples of each that come near the other's whole motion are paired.
  std::vector<const Sample*> xs, ys;
  for (const auto& x : sa->samples)
    if (boxes_meet(x.box, sb->box, kArmClearanceM)) xs.push_back(&x);
  for (const auto& y : sb->samples)
    if (!xs.empty() && boxes_meet(y.box, sa->box, kArmClearanceM)) ys.push_back(&y);
  double closest = std::numeric_limits<double>::infinity();
  for (const auto* xp : xs) {
    const Sample& x = *xp;
    for (const auto* yp : ys) {
      const Sample& y = *yp;
      if (!boxes_meet(x.box, y.box, kArmClearanceM)) continue;
      for (std::size_t i = 0; i < x.capsules.size(); ++i) {
        for (std::size_t j = 0; j < y.capsules.size(); ++j) {
          const double gap = detail::segment_distance(x.capsules[i].first, x.capsules[i].second,
                                                      y.capsules[j].first, y.capsules[j].second) -
                             ea.links[i].radius_m - eb.links[j].radius_m;
          if (gap < kArmClearanceM && gap < closest) {
            closest = gap;
            found = core::ArmContact{ea.links[i].name, eb.links[j].name, gap};
          }
        }
      }
    }
  }
  std::unique_lock lock(mu_);
  meets_.emplace(key, found);
  return found;
}

std::optional<Eigen::VectorXd> KinematicsCache::solve(const std::string& robot,
                                                      const Eigen::Isometry3d& tool) const {
  Key key{};
  const auto* q = solved(robot, tool, key);
  if (!q) return std::nullopt;
  return *q;
}

const KinematicsCache::Solved* KinematicsCache::answer(const std::string& robot,
                                                       const Eigen::Isometry3d& tool,
                                                       Key& key) const {
  const auto at = index_.find(robot);
  if (at == index_.end()) return nullptr;
  const std::uint32_t index = at->second;
  const Arm& arm = arms_[index].arm;
  const Eigen::Isometry3d relative = arm.base.inverse() * tool;
  {
    // Outside the reach bounds (most robots of a large cell for any one pose): a proof, and
    // not worth an entry.
    static const Solved kOutside{std::nullopt, Reach::kUnreachable, ""};
    const auto& b = arm.model->reach_bounds();
    const double d = (relative.translation() - b.centre).norm();
    if (d > b.outer_m + 1e-3 || d < b.inner_m - 1e-3) return &kOutside;
  }
  key = Key{};
  key.robot = index;
  for (int i = 0; i < 3; ++i) {
    key.p[i] =
        static_cast<std::int32_t>(round_half_away(relative.translation()[i] / kPositionStep));
  }
  Eigen::Quaterniond q(relative.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double c[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 4; ++i)
    key.q[i] = static_cast<std::int32_t>(round_half_away(c[i] / kRotationStep));
  // Entries are never erased, and an unordered_map's nodes stay where they are: a pointer to
  // one stays valid while others are added.
  {
    std::shared_lock lock(mu_);
    if (auto it = cache_.find(key); it != cache_.end()) return &it->second;
  }
  // Solve for the quantized pose, so the answer is the bucket's, not the first caller's.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(key.p[0], key.p[1], key.p[2]) * kPositionStep;
  target.linear() = Eigen::Quaterniond(key.q[0] * kRotationStep, key.q[1] * kRotationStep,
                                       key.q[2] * kRotationStep, key.q[3] * kRotationStep)
                        .normalized()
                        .toRotationMatrix();
  // The restarts (numerical arms only) depend on the relative pose and the run's seed, not on
  // which robot asks.
  Key relative_key = key;
  relative_key.robot = 0;
  std::mt19937_64 rng(mix(seed_, KeyHash{}(relative_key)));
  RobotModel::IkOptions options;
  options.restarts = kNumericalRestarts;
  auto got = arm.model->solve(target, arm.home, rng, options);
  Solved solved;
  solved.q = std::move(got.q);
  solved.why = std::move(got.why);
  switch (got.status) {
    case RobotModel::IkAnswer::Status::kFound:
      solved.reach = Reach::kReached;
      break;
    case RobotModel::IkAnswer::Status::kUnreachable:
      solved.reach = Reach::kUnreachable;
      break;
    case RobotModel::IkAnswer::Status::kNotFound:
      solved.reach = Reach::kNotFound;
      break;
  }
  std::unique_lock lock(mu_);
  return &cache_.emplace(key, std::move(solved)).first->second;
}

bool KinematicsCache::reachable(const std::string& robot, const Eigen::Isometry3d& tool) const {
  Key key{};
  return solved(robot, tool, key) != nullptr;
}

core::Kinematics::Reach KinematicsCache::reach(const std::string& robot,
                                               const Eigen::Isometry3d& tool) const {
  Key key{};
  const Solved* s = answer(robot, tool, key);
  return s ? s->reach : Reach::kUnreachable;
}

std::string KinematicsCache::why_not(const std::string& robot,
                                     const Eigen::Isometry3d& tool) const {
  Key key{};
  const Solved* s = answer(robot, tool, key);
  if (!s) return "no robot '" + robot + "'";
  if (s->q) return "";
  if (!s->why.empty()) return s->why;
  const auto& arm = arms_[index_.at(robot)].arm;
  const auto& b = arm.model->reach_bounds();
  const double d = ((arm.base.inverse() * tool).translation() - b.centre).norm();
  return fmt::format(
      "the pose is {:.3f} m from the arm's first joint, outside its reach bounds "
      "[{:.3f}, {:.3f}] m",
      d, b.inner_m, b.outer_m);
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
