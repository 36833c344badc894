// The orderings the arm check adds (docs/patterns.md, "Arms that do not collide") are a choice
// of the plan like a robot or a grip point: of every way to order the motions that would meet,
// the one with the least estimated makespan. Checked against a brute force written here, on
// seeded random plans whose conflicts a fake kinematics scripts (which motions meet is all the
// ordering depends on).

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "../../planner/src/arms.hpp"

namespace mrs::planner {
namespace {

/// A motion of a robot, known by where it goes (x of the target: the step's index).
struct Sweep final : core::ArmSweep {
  std::string robot;
  int move = -1;  // -1: standing
};

/// Motions meet when the plan's script says so; standing arms never do.
class ScriptedKinematics final : public core::Kinematics {
 public:
  explicit ScriptedKinematics(std::set<std::pair<int, int>> meets) : meets_(std::move(meets)) {}
  bool reachable(const std::string&, const Eigen::Isometry3d&) const override { return true; }
  double travel_time_s(const std::string&, const Eigen::Isometry3d&,
                       const Eigen::Isometry3d&) const override {
    return 1;
  }
  bool arms_may_meet(const std::string&, const std::string&) const override { return true; }
  using core::Kinematics::arms_meet;
  std::shared_ptr<const core::ArmSweep> arm_sweep(const std::string& robot,
                                                  const Eigen::Isometry3d& from,
                                                  const Eigen::Isometry3d& to) const override {
    auto s = std::make_shared<Sweep>();
    s->robot = robot;
    if (!from.isApprox(to)) s->move = static_cast<int>(std::lround(to.translation().x()));
    return s;
  }
  std::optional<core::ArmContact> arms_meet(const core::ArmSweep& a,
                                            const core::ArmSweep& b) const override {
    const auto& x = static_cast<const Sweep&>(a);
    const auto& y = static_cast<const Sweep&>(b);
    if (x.move < 0 || y.move < 0) return std::nullopt;
    if (!meets_.count(std::minmax(x.move, y.move))) return std::nullopt;
    return core::ArmContact{"link_a", "link_b", -0.01};
  }

 private:
  std::set<std::pair<int, int>> meets_;
};

struct Case {
  std::vector<PlanStep> steps;
  std::set<std::pair<int, int>> meets;  // step indices of motions that would meet
};

/// `robots` robots, each with a chain of 1-3 moves of random durations (some waiting for a
/// step of another robot), and random pairs of moves of different robots that would meet.
Case random_case(std::mt19937& rng, int robots) {
  Case c;
  std::uniform_int_distribution<int> moves(1, 3), tenths(5, 40), coin(0, 3);
  std::vector<std::vector<int>> of(static_cast<std::size_t>(robots));
  for (int r = 0; r < robots; ++r) {
    const int n = moves(rng);
    for (int k = 0; k < n; ++k) {
      PlanStep s;
      const int i = static_cast<int>(c.steps.size());
      s.id = core::StepId{"s" + std::to_string(i + 1)};
      s.robot = core::RobotId{"robot_" + std::to_string(r)};
      s.primitive.kind = StepKind::kMoveTo;
      s.primitive.target = Pose::Identity();
      s.primitive.target.translation().x() = i;
      auto& mine = of[static_cast<std::size_t>(r)];
      if (!mine.empty()) s.after.push_back(c.steps[static_cast<std::size_t>(mine.back())].id);
      if (i > 0 && coin(rng) == 0) {  // waits for an earlier step of another robot
        const int j = std::uniform_int_distribution<int>(0, i - 1)(rng);
        if (c.steps[static_cast<std::size_t>(j)].robot != s.robot)
          s.after.push_back(c.steps[static_cast<std::size_t>(j)].id);
      }
      s.end_s = tenths(rng) / 10.0;  // the duration, scheduled below
      mine.push_back(i);
      c.steps.push_back(std::move(s));
    }
  }
  reschedule(c.steps);
  for (std::size_t i = 0; i < c.steps.size(); ++i) {
    for (std::size_t j = i + 1; j < c.steps.size(); ++j) {
      if (c.steps[i].robot != c.steps[j].robot && coin(rng) == 0)
        c.meets.insert({static_cast<int>(i), static_cast<int>(j)});
    }
  }
  return c;
}

double makespan(const std::vector<PlanStep>& steps) {
  double m = 0;
  for (const auto& s : steps) m = std::max(m, s.end_s);
  return m;
}

/// Whether `i` comes before `j` in the steps' order (transitively).
bool before(const std::vector<PlanStep>& steps, std::size_t i, std::size_t j) {
  std::vector<char> seen(steps.size(), 0);
  std::vector<std::size_t> todo = {j};
  while (!todo.empty()) {
    const std::size_t k = todo.back();
    todo.pop_back();
    for (const auto& a : steps[k].after) {
      const auto p = static_cast<std::size_t>(std::stoul(a.str().substr(1)) - 1);
      if (p == i) return true;
      if (!seen[p]) {
        seen[p] = 1;
        todo.push_back(p);
      }
    }
  }
  return false;
}

/// The least makespan over every orientation of every pair that meets (one waits for the
/// other), cycles excluded; +infinity when none.
double brute_force(const Case& c) {
  const std::vector<std::pair<int, int>> pairs(c.meets.begin(), c.meets.end());
  double best = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1U << pairs.size()); ++mask) {
    auto steps = c.steps;
    bool cycle = false;
    for (std::size_t k = 0; k < pairs.size() && !cycle; ++k) {
      auto [x, y] = pairs[k];
      if (mask & (1U << k)) std::swap(x, y);
      const auto xi = static_cast<std::size_t>(x), yi = static_cast<std::size_t>(y);
      if (before(steps, yi, xi)) {
        cycle = true;
        break;
      }
      steps[yi].after.push_back(steps[xi].id);  // y waits for x
    }
    if (cycle) continue;
    reschedule(steps);
    best = std::min(best, makespan(steps));
  }
  return best;
}

TEST(ArmsOrderTest, TheOrderingsChosenHaveTheLeastMakespan) {
  std::mt19937 rng(7);
  auto model = std::make_shared<core::WorkcellModel>();
  for (int r = 0; r < 3; ++r) {
    core::RobotSpec spec;
    spec.id = "robot_" + std::to_string(r);
    spec.tool_pose.translation().x() = -1;  // nowhere any move goes
    model->robots.push_back(spec);
  }
  const Projection world(model);
  int cases = 0, with_conflicts = 0, improved = 0;
  for (int n = 0; n < 300; ++n) {
    Case c = random_case(rng, 3);
    if (c.meets.size() > 10) continue;  // the brute force stays small
    ++cases;
    const double expected = brute_force(c);
    const ScriptedKinematics kin(c.meets);
    auto steps = c.steps;
    const double unordered = makespan(steps);
    const auto cleared = clear_arms(steps, world, kin, {}, true);
    if (!std::isfinite(expected)) {
      EXPECT_TRUE(cleared.failure.has_value()) << "case " << n;
      continue;
    }
    ASSERT_FALSE(cleared.failure.has_value()) << "case " << n << ": " << *cleared.failure;
    EXPECT_NEAR(makespan(steps), expected, 1e-9) << "case " << n;
    if (!c.meets.empty()) ++with_conflicts;
    if (makespan(steps) > unordered + 1e-9) ++improved;
    // Every pair that meets is ordered one way or the other.
    for (const auto& [x, y] : c.meets) {
      const auto xi = static_cast<std::size_t>(x), yi = static_cast<std::size_t>(y);
      EXPECT_TRUE(steps[yi].start_s >= steps[xi].end_s - 1e-9 ||
                  steps[xi].start_s >= steps[yi].end_s - 1e-9)
          << "case " << n << ": s" << x + 1 << " and s" << y + 1 << " overlap";
    }
  }
  EXPECT_GT(cases, 100);
  EXPECT_GT(with_conflicts, 50);
  EXPECT_GT(improved, 20);  // the orderings cost time in many cases: the choice matters
}

}  // namespace
}  // namespace mrs::planner
