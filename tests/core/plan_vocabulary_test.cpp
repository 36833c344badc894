// The vocabulary every module shares: the step kinds' one name table, and the one drag rule.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "mrs/core/plan.hpp"
#include "mrs/core/workcell_model.hpp"

namespace mrs::core {
namespace {

TEST(PlanVocabularyTest, EachStepKindHasOneNameAndOneNumber) {
  ASSERT_EQ(step_kind_names().size(), kStepKinds);
  for (std::size_t i = 0; i < kStepKinds; ++i) {
    const auto k = step_kind_at(i);
    ASSERT_TRUE(k);
    EXPECT_EQ(static_cast<std::size_t>(*k), i);
    EXPECT_EQ(step_kind(to_string(*k)), k);
  }
  EXPECT_EQ(std::string(to_string(StepKind::kMoveTo)), "move_to");
  EXPECT_EQ(std::string(to_string(StepKind::kWeld)), "weld");
  EXPECT_FALSE(step_kind_at(kStepKinds));  // off the table: no kind (not a weld)
  EXPECT_FALSE(step_kind("welds"));
}

LocationSpec location() {
  LocationSpec l;
  l.name = "bench";
  l.center.translation() = Eigen::Vector3d(1.0, 2.0, 0.30);
  l.size_m = Eigen::Vector3d(0.6, 0.4, 0.20);  // its floor at z = 0.20
  return l;
}

TEST(PlanVocabularyTest, ADragRestsTheBoxOnTheLocationsFloorAsTheObjectStands) {
  const Eigen::Vector3d box(0.30, 0.10, 0.05);
  const Eigen::Vector3d offset(0.02, -0.01, 0);
  // Upright: raised by half its height.
  const auto upright = drag_destination(location(), offset, Eigen::Matrix3d::Identity(), box);
  EXPECT_TRUE(upright.isApprox(Eigen::Vector3d(1.02, 1.99, 0.20 + 0.025)));
  // Turned about x by 90 degrees: its 0.10 m side stands up, and it rests on that side.
  const Eigen::Matrix3d on_side = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix();
  const auto side = drag_destination(location(), offset, on_side, box);
  EXPECT_NEAR(side.z(), 0.20 + 0.05, 1e-12);
  // Whatever the turn, the lowest corner of the turned box touches the floor.
  for (double a : {0.3, 0.9, 1.7, 2.6}) {
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 3).normalized())).matrix();
    const auto c = drag_destination(location(), offset, r, box);
    double lowest = 1e9;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1 ? 0.5 : -0.5) * box.x(),
                                  (corner & 2 ? 0.5 : -0.5) * box.y(),
                                  (corner & 4 ? 0.5 : -0.5) * box.z());
      lowest = std::min(lowest, (c + r * local).z());
    }
    EXPECT_NEAR(lowest, 0.20, 1e-12) << "turned by " << a;
  }
  // A point given: there, plus the offset, whatever the box.
  EXPECT_TRUE(drag_destination(Eigen::Vector3d(0.5, 0.5, 0.5), offset)
                  .isApprox(Eigen::Vector3d(0.52, 0.49, 0.5)));
}

}  // namespace
}  // namespace mrs::core
