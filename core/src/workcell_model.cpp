#include "mrs/core/workcell_model.hpp"

#include <algorithm>
#include <cmath>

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

std::string composite_id(const std::string& a, const std::string& b) { return a + "+" + b; }

}  // namespace mrs::core
