#include "mrs/sim/closed_form_ik.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace mrs::sim {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
/// Lines closer than this meet; directions whose cross product is shorter are parallel.
constexpr double kMeetM = 1e-9;
constexpr double kParallel = 1e-9;
/// How far past +-1 a cosine may be and still give a tangent solution (clamped): rounding, and
/// poses a hair outside the workspace (a cache's quantization of a pose at full stretch). Such
/// a solution is only near the pose; the caller checks it, and a clamped branch that fails the
/// check is no proof of unreachable.
constexpr double kCosineSlack = 1e-6;
constexpr double kDegenerate = 1e-12;

double wrap(double a) {
  a = std::remainder(a, 2 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2 * kPi : a;
}

Vec3 perp(const Vec3& v, const Vec3& w) { return v - w * w.dot(v); }

/// The solutions of A cos t + B sin t = C. `continuum` when every t is one (A = B = C = 0).
struct Trig {
  double t[2] = {0, 0};
  int n = 0;
  bool continuum = false;
  bool clamped = false;  ///< the cosine was past +-1 (within the slack)
};
Trig solve_trig(double a, double b, double c, double scale) {
  Trig out;
  const double r = std::hypot(a, b);
  if (r <= kDegenerate * scale) {
    out.continuum = std::abs(c) <= kDegenerate * scale;
    return out;
  }
  double ratio = c / r;
  if (ratio > 1 + kCosineSlack || ratio < -1 - kCosineSlack) return out;
  out.clamped = std::abs(ratio) > 1;
  ratio = std::clamp(ratio, -1.0, 1.0);
  const double phi = std::atan2(b, a);
  const double d = std::acos(ratio);
  out.t[out.n++] = wrap(phi + d);
  if (d > 1e-12) out.t[out.n++] = wrap(phi - d);
  return out;
}

/// The angles t with (R(w, t) a) . v = k, w a unit axis.
Trig rotated_dot(const Vec3& w, const Vec3& a, const Vec3& v, double k) {
  const Vec3 ap = perp(a, w);
  const double scale = std::max(1.0, a.norm() * v.norm());
  return solve_trig(ap.dot(v), w.cross(a).dot(v), k - w.dot(a) * w.dot(v), scale);
}

/// The angle t with R(w, t) u pointing as v does about w (the components along w agree by
/// construction); nothing when either is on the axis.
std::optional<double> rotation_onto(const Vec3& w, const Vec3& u, const Vec3& v) {
  const Vec3 up = perp(u, w), vp = perp(v, w);
  if (up.norm() <= kDegenerate || vp.norm() <= kDegenerate) return std::nullopt;
  return std::atan2(w.dot(up.cross(vp)), up.dot(vp));
}

Eigen::Matrix3d rot(const Vec3& w, double t) { return Eigen::AngleAxisd(t, w).toRotationMatrix(); }

/// The distance from point x to the line through p along unit w.
double line_distance(const Vec3& x, const Vec3& p, const Vec3& w) { return perp(x - p, w).norm(); }

}  // namespace

std::optional<ClosedFormIk> ClosedFormIk::fit(const std::vector<Axis>& axes,
                                              const Eigen::Isometry3d& tool_at_zero,
                                              std::string& why) {
  if (axes.size() != 6) {
    why = std::to_string(axes.size()) + " moving joints (the closed form is for 6)";
    return std::nullopt;
  }
  ClosedFormIk k;
  for (std::size_t i = 0; i < 6; ++i) {
    if (axes[i].w.norm() < 0.5) {
      why = "joint " + std::to_string(i + 1) + " has no axis";
      return std::nullopt;
    }
    k.axes_[i] = {axes[i].w.normalized(), axes[i].p};
  }
  const auto& a = k.axes_;
  if (a[1].w.cross(a[2].w).norm() > kParallel) {
    why = "joints 2 and 3 are not parallel";
    return std::nullopt;
  }
  if (a[0].w.cross(a[1].w).norm() < 1e-6) {
    why = "joints 1 and 2 are parallel";
    return std::nullopt;
  }
  if (a[3].w.cross(a[4].w).norm() < 1e-6 || a[4].w.cross(a[5].w).norm() < 1e-6) {
    why = "two consecutive wrist axes are parallel";
    return std::nullopt;
  }
  // Where axes 4 and 5 come closest (the textbook solution for two lines).
  const Vec3 d = a[4].p - a[3].p;
  const double c = a[3].w.dot(a[4].w);
  const double den = 1 - c * c;
  const double s = (a[3].w.dot(d) - c * a[4].w.dot(d)) / den;
  const double t = (c * a[3].w.dot(d) - a[4].w.dot(d)) / den;
  const Vec3 on4 = a[3].p + a[3].w * s, on5 = a[4].p + a[4].w * t;
  const Vec3 wc = (on4 + on5) / 2;
  const double miss =
      std::max({line_distance(wc, a[3].p, a[3].w), line_distance(wc, a[4].p, a[4].w),
                line_distance(wc, a[5].p, a[5].w)});
  if (miss > kMeetM) {
    std::ostringstream m;
    m << "axes 4, 5 and 6 do not meet in one point (they miss by " << miss
      << " m): not a spherical wrist";
    why = m.str();
    return std::nullopt;
  }
  if (line_distance(a[2].p, a[1].p, a[1].w) < 1e-6) {
    why = "joints 2 and 3 are on one line";
    return std::nullopt;
  }
  if (line_distance(wc, a[2].p, a[2].w) < 1e-6) {
    why = "the wrist centre is on joint 3's axis";
    return std::nullopt;
  }
  k.tool_at_zero_ = tool_at_zero;
  k.wrist_ = wc;
  k.wrist_in_tool_ = tool_at_zero.inverse() * wc;
  k.lateral_ = (wc - a[0].p).dot(a[1].w);
  return k;
}

ClosedFormIk::Solutions ClosedFormIk::solve(const Eigen::Isometry3d& target,
                                            const Eigen::Matrix<double, 6, 1>& free,
                                            const std::array<double, 4>& wrist_limits) const {
  Solutions out;
  const auto& a = axes_;
  const Vec3 wt = target * wrist_in_tool_;  // where the wrist centre must be

  // Joint 1: rotations about the parallel axes 2 and 3 keep the wrist centre's offset along
  // them, so after joint 1 that offset, measured along joint 2's turned axis, is lateral_.
  std::vector<double> q1s;
  {
    const Trig t1 = rotated_dot(a[0].w, a[1].w, wt - a[0].p, lateral_);
    if (t1.continuum) {
      out.singular = true;  // the wrist centre on joint 1's axis: joint 1 is free
      q1s.push_back(wrap(free[0]));
      q1s.push_back(0.0);
    }
    for (int i = 0; i < t1.n; ++i) q1s.push_back(t1.t[i]);
    out.clamped = out.clamped || t1.clamped;
  }
  const Eigen::Matrix3d tool_rot_t = tool_at_zero_.linear().transpose();
  for (const double q1 : q1s) {
    const Eigen::Matrix3d r1 = rot(a[0].w, q1);
    const Vec3 xt = a[0].p + r1.transpose() * (wt - a[0].p);  // the target before joint 1
    // Joint 3: the wrist centre's distance from joint 2's axis.
    const Vec3 arm = perp(wrist_ - a[2].p, a[2].w);
    const Vec3 back = perp(a[1].p - a[2].p, a[2].w);
    const double reach2 = perp(xt - a[1].p, a[1].w).squaredNorm();
    const Trig t3 =
        rotated_dot(a[2].w, arm, back, (arm.squaredNorm() + back.squaredNorm() - reach2) / 2);
    out.clamped = out.clamped || t3.clamped;
    for (int i3 = 0; i3 < t3.n; ++i3) {
      const double q3 = t3.t[i3];
      const Eigen::Matrix3d r3 = rot(a[2].w, q3);
      const Vec3 x = a[2].p + r3 * (wrist_ - a[2].p);
      // Joint 2: turn the wrist centre onto the target.
      double q2 = wrap(free[1]);
      if (auto t2 = rotation_onto(a[1].w, x - a[1].p, xt - a[1].p)) {
        q2 = *t2;
      } else {
        out.singular = true;  // the wrist centre on joint 2's axis: joint 2 is free
      }
      const Eigen::Matrix3d r123 = r1 * rot(a[1].w, q2) * r3;
      // The wrist: R4 R5 R6 = what remains of the tool's rotation.
      const Eigen::Matrix3d rest = r123.transpose() * target.linear() * tool_rot_t;
      solve_wrist(rest, {q1, q2, q3}, free, wrist_limits, out);
    }
  }
  return out;
}

void ClosedFormIk::solve_wrist(const Eigen::Matrix3d& rest, const std::array<double, 3>& arm,
                               const Eigen::Matrix<double, 6, 1>& free,
                               const std::array<double, 4>& wrist_limits, Solutions& out) const {
  const auto& a = axes_;
  const Vec3 e6 = perp(std::abs(a[5].w.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY(), a[5].w)
                      .normalized();  // any direction at right angles to axis 6
  const Vec3& w4 = a[3].w;
  const Vec3& w5 = a[4].w;
  const Vec3 p = a[5].w;  // axis 6 stays put under R6
  const Vec3 qv = rest * p;
  const double c = w4.dot(w5);
  const double den = 1 - c * c;
  const double alpha = (w4.dot(qv) - c * w5.dot(p)) / den;
  const double beta = (w5.dot(p) - c * w4.dot(qv)) / den;
  const Vec3 n = w4.cross(w5);
  double g2 =
      (p.squaredNorm() - alpha * alpha - beta * beta - 2 * alpha * beta * c) / n.squaredNorm();
  if (g2 < -kCosineSlack) return;
  out.clamped = out.clamped || g2 < 0;
  g2 = std::max(0.0, g2);
  const double g = std::sqrt(g2);
  const double gammas[2] = {g, -g};
  for (int ig = 0; ig < (g > 1e-12 ? 2 : 1); ++ig) {
    const Vec3 z = alpha * w4 + beta * w5 + gammas[ig] * n;
    const auto t5 = rotation_onto(w5, p, z);
    const double q5 = t5 ? *t5 : 0.0;
    std::vector<double> q4s;
    if (auto t4 = rotation_onto(w4, z, qv)) {
      q4s.push_back(*t4);
    } else {
      // Axes 4 and 6 in line: only q6 + s q4 is fixed (s = +-1). The values of q4 that
      // keep both within their limits form intervals whose ends are the limits of q4 or
      // the values putting q6 at one of its limits: those, and the caller's value, are
      // tried, so one within the limits is among them if any is.
      out.singular = true;
      const Eigen::Matrix3d r5 = rot(w5, q5);
      const auto at = [&](double q4) {
        return rotation_onto(a[5].w, e6, (rot(w4, q4) * r5).transpose() * rest * e6);
      };
      const auto q6_0 = at(0.0), q6_1 = at(1.0);
      q4s.push_back(wrap(free[3]));
      q4s.push_back(wrap(wrist_limits[0]));
      q4s.push_back(wrap(wrist_limits[1]));
      if (q6_0 && q6_1) {
        const double slope = wrap(*q6_1 - *q6_0) > 0 ? 1.0 : -1.0;
        q4s.push_back(wrap((wrist_limits[2] - *q6_0) / slope));
        q4s.push_back(wrap((wrist_limits[3] - *q6_0) / slope));
      }
    }
    for (const double q4 : q4s) {
      const Eigen::Matrix3d r45 = rot(w4, q4) * rot(w5, q5);
      const auto t6 = rotation_onto(a[5].w, e6, r45.transpose() * rest * e6);
      if (!t6) continue;
      Eigen::Matrix<double, 6, 1> q;
      q << wrap(arm[0]), wrap(arm[1]), wrap(arm[2]), wrap(q4), wrap(q5), wrap(*t6);
      out.q.push_back(q);
    }
  }
}

std::string ClosedFormIk::describe() const {
  std::ostringstream m;
  m.precision(6);
  m << "wrist centre at zero (" << wrist_.x() << ", " << wrist_.y() << ", " << wrist_.z()
    << ") m, offset along joint 2 " << lateral_ << " m";
  return m.str();
}

}  // namespace mrs::sim
