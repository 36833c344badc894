#pragma once

// How the simulation turns an arm link's capsule (ODE's capsules lie along their z axis) onto
// the line between two frames' origins (Workcell::Impl::place_arm), every step of every moving
// arm. Tested against Eigen's FromTwoVectors (tests/sim/capsule_rotation_test.cpp).

#include <Eigen/Core>
#include <cmath>

namespace mrs::sim {

/// A rotation that takes z along `d`, as a unit quaternion in ODE's order (w, x, y, z); a
/// capsule is the same turned about its axis, so any one will do, and this one is well
/// conditioned everywhere. Where d points up or sideways (d.z >= 0), the shortest: (1 + v.z,
/// z x v) for the unit v along d, divided by its norm (at least 1). Where it points down, the
/// shortest rotation from -z to v after half a turn about x: (-v.y, 1 - v.z, 0, v.x), its norm
/// at least sqrt(2). A zero `d` leaves z where it is.
inline void capsule_rotation(const Eigen::Vector3d& d, double out[4]) {
  const double n = d.norm();
  const Eigen::Vector3d v = n > 0 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
  double q[4];
  if (v.z() >= 0) {
    q[0] = 1 + v.z(), q[1] = -v.y(), q[2] = v.x(), q[3] = 0;  // z x v = (-v.y, v.x, 0)
  } else {
    q[0] = -v.y(), q[1] = 1 - v.z(), q[2] = 0, q[3] = v.x();
  }
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) out[i] = q[i] / norm;
}

}  // namespace mrs::sim
