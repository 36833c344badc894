#include "mrs/core/workcell_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace mrs::core {
namespace {

template <typename Vec>
auto* find_by_id(Vec& v, const std::string& id) {
  auto it = std::find_if(v.begin(), v.end(), [&](const auto& e) { return e.id == id; });
  return it == v.end() ? nullptr : &*it;
}

}  // namespace

bool RobotSpec::can(const std::string& capability) const {
  return std::find(capabilities.begin(), capabilities.end(), capability) != capabilities.end();
}

const ToolSpec* RobotSpec::tool(const std::string& name) const {
  auto it =
      std::find_if(tools.begin(), tools.end(), [&](const ToolSpec& t) { return t.name == name; });
  return it == tools.end() ? nullptr : &*it;
}

bool LocationSpec::contains(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d local = center.inverse() * point;
  return (local.array().abs() <= (size_m.array() / 2 + 1e-9)).all();
}

const RobotSpec* WorkcellModel::robot(const std::string& id) const {
  return find_by_id(robots, id);
}
const ObjectSpec* WorkcellModel::object(const std::string& id) const {
  return find_by_id(objects, id);
}
RobotSpec* WorkcellModel::robot(const std::string& id) { return find_by_id(robots, id); }
ObjectSpec* WorkcellModel::object(const std::string& id) { return find_by_id(objects, id); }
const LocationSpec* WorkcellModel::location(const std::string& name) const {
  auto it = std::find_if(locations.begin(), locations.end(),
                         [&](const LocationSpec& l) { return l.name == name; });
  return it == locations.end() ? nullptr : &*it;
}

Eigen::Vector3d drag_destination(const LocationSpec& location, const Eigen::Vector3d& offset,
                                 const Eigen::Matrix3d& orientation,
                                 const Eigen::Vector3d& box_size) {
  Eigen::Vector3d centre = location.center.translation() + offset;
  centre.z() += (-location.size_m.z() + (orientation.cwiseAbs() * box_size).z()) / 2;
  return centre;
}

double yaw_of(const Eigen::Matrix3d& orientation) {
  const Eigen::Vector3d x = orientation.col(0);
  if (std::hypot(x.x(), x.y()) > 1e-9) return std::atan2(x.y(), x.x());
  const Eigen::Vector3d y = orientation.col(1);
  return std::remainder(std::atan2(y.y(), y.x()) - std::numbers::pi / 2, 2 * std::numbers::pi);
}

Eigen::Matrix3d with_yaw(const Eigen::Matrix3d& orientation, double yaw_rad) {
  const double turn = std::remainder(yaw_rad - yaw_of(orientation), 2 * std::numbers::pi);
  return Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * orientation;
}

std::string composite_id(const std::string& a, const std::string& b) { return a + "+" + b; }

ObjectSpec compose(const std::string& id, const ObjectSpec& a, const Eigen::Isometry3d& pose_a,
                   const ObjectSpec& b, const Eigen::Isometry3d& pose_b) {
  ObjectSpec c;
  c.id = id;
  c.kind = kCompositeKind;
  c.mass_kg = a.mass_kg + b.mass_kg;
  c.parts = {a.id, b.id};
  for (const auto& sa : a.welding_spots) {
    for (const auto& sb : b.welding_spots) {
      const double d = (pose_a * sa.position - pose_b * sb.position).norm();
      if (!c.weld_gap_m || d < *c.weld_gap_m) c.weld_gap_m = d;
    }
  }
  // A first frame: the axes of `a` at the parts' centre of mass; then centred on their box.
  Eigen::Isometry3d frame = pose_a;
  frame.translation() =
      (pose_a.translation() * a.mass_kg + pose_b.translation() * b.mass_kg) / c.mass_kg;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  const std::pair<const ObjectSpec*, const Eigen::Isometry3d*> parts[] = {{&a, &pose_a},
                                                                          {&b, &pose_b}};
  for (const auto& [part, pose] : parts) {
    const Eigen::Isometry3d local = frame.inverse() * *pose;
    const Eigen::Vector3d h = local.linear().cwiseAbs() * (part->size_m / 2);
    lo = lo.cwiseMin(local.translation() - h);
    hi = hi.cwiseMax(local.translation() + h);
    for (auto g : part->grip_points) {
      g.name = part->id + "/" + g.name;
      g.pose = local * g.pose;
      c.grip_points.push_back(std::move(g));
    }
    for (auto w : part->welding_spots) {
      w.name = part->id + "/" + w.name;
      w.position = local * w.position;
      c.welding_spots.push_back(std::move(w));
    }
  }
  const Eigen::Vector3d centre = (lo + hi) / 2;
  c.size_m = hi - lo;
  frame.translation() += frame.linear() * centre;
  for (auto& g : c.grip_points) g.pose.translation() -= centre;
  for (auto& w : c.welding_spots) w.position -= centre;
  c.pose = frame;
  c.wireframe = frame;
  return c;
}

}  // namespace mrs::core
