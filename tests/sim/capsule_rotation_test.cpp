// The closed-form rotation of an arm link's capsule (sim/src/capsule_rotation.hpp): it takes z
// along the link to rounding, and where it claims the shortest rotation it is Eigen's
// FromTwoVectors (a second algorithm), on random directions and on the awkward ones.
#include "capsule_rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace mrs::sim {
namespace {

Eigen::Quaterniond rotation_of(const Eigen::Vector3d& d) {
  double q[4];
  capsule_rotation(d, q);
  return {q[0], q[1], q[2], q[3]};
}

void expect_takes_z_along(const Eigen::Vector3d& d) {
  SCOPED_TRACE(::testing::Message() << "d = " << d.transpose());
  const Eigen::Quaterniond q = rotation_of(d);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  const Eigen::Vector3d z = q * Eigen::Vector3d::UnitZ();
  EXPECT_LT((z - d.normalized()).norm(), 1e-14);
  // Pointing up or sideways, the shortest such rotation: Eigen's, up to the quaternion's sign
  // (the same rotation then).
  if (d.z() >= 0) {
    const Eigen::Quaterniond e = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d);
    EXPECT_NEAR(std::abs(q.dot(e)), 1.0, 1e-9);
  }
}

TEST(CapsuleRotationTest, TakesZAlongRandomDirectionsByTheShortestRotation) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d d(n(rng), n(rng), n(rng));
    const double scale = std::pow(10.0, (i % 9) - 4);  // links of 0.1 mm to 10 km
    expect_takes_z_along(d * scale);
  }
}

TEST(CapsuleRotationTest, TheAxesAndTheDirectionsNextToOppositeZ) {
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1, 0, 0),
        Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(1e-9, 0, -1), Eigen::Vector3d(0, 1e-13, -1),
        Eigen::Vector3d(1e-7, -1e-7, -0.3)})
    expect_takes_z_along(d);
  // A zero-length link keeps its capsule along z.
  EXPECT_TRUE(rotation_of(Eigen::Vector3d::Zero()).isApprox(Eigen::Quaterniond::Identity()));
}

}  // namespace
}  // namespace mrs::sim
