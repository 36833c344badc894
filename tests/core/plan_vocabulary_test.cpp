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

TEST(PlanVocabulary, AHeadingAboutTheVerticalIsSetWithTheTiltKept) {
  const auto rz = [](double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); };
  EXPECT_NEAR(yaw_of(Eigen::Matrix3d::Identity()), 0, 1e-12);
  EXPECT_NEAR(yaw_of(rz(M_PI / 2)), M_PI / 2, 1e-12);
  EXPECT_NEAR(yaw_of(rz(-2.5)), -2.5, 1e-12);
  // Set from any heading to any other: the heading is the one asked, within a turn.
  const Eigen::Matrix3d on_side = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix();
  for (double from : {0.0, 0.7, -3.0}) {
    for (double to : {0.0, M_PI / 2, -M_PI / 3, 3.1, 7.0}) {
      const Eigen::Matrix3d r = with_yaw(rz(from) * on_side, to);
      EXPECT_NEAR(std::remainder(yaw_of(r) - to, 2 * M_PI), 0, 1e-12) << from << " to " << to;
      // A turn about the vertical only: the part still lies on its side (its y axis vertical).
      EXPECT_NEAR(std::abs((r * Eigen::Vector3d::UnitY()).z()), 1, 1e-12);
      EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
    }
  }
  // Its x axis vertical: the heading is the y axis's, less a quarter turn; still exact.
  const Eigen::Matrix3d upright = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).matrix();
  EXPECT_NEAR(yaw_of(with_yaw(upright, 1.0)), 1.0, 1e-12);
  EXPECT_NEAR(yaw_of(upright), 0, 1e-12);
}

}  // namespace
}  // namespace mrs::core
