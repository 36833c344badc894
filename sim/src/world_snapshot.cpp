#include "mrs/sim/world_snapshot.hpp"

#include <random>

namespace mrs::sim {

WorldSnapshot::WorldSnapshot(const Workcell& w, const std::set<std::string>& unavailable)
    : time_s_(w.time_s()), locations_(w.locations()) {
  for (const auto& id : w.robots()) {
    robots_.emplace(id, Robot{w.shared_model(id), w.base(id), w.joints(id), w.tool_pose(id),
                              w.held_by(id), unavailable.count(id) == 0});
  }
  for (const auto& id : w.objects()) {
    const auto& spec = w.spec(id);
    objects_.emplace(id, Object{w.solid_pose(id), w.wireframe_pose(id), w.bounding_box(id),
                                spec.welding_spots, spec.kind, w.parts_of(id)});
  }
  auto in = w.objects_in_locations();
  for (std::size_t i = 0; i < locations_.size(); ++i)
    blocking_[locations_[i].name] = std::move(in[i]);
}

bool WorldSnapshot::inside_any_workspace(const Eigen::Vector3d& point) const {
  for (const auto& [id, r] : robots_) {
    if (inside_workspace(id, point)) return true;
  }
  return false;
}

std::optional<std::string> WorldSnapshot::welding_location_at(const Eigen::Vector3d& point) const {
  for (const auto& l : locations_) {
    if (l.kind == "welding" && l.contains(point)) return l.name;
  }
  return std::nullopt;
}

std::vector<std::string> WorldSnapshot::wireframes_at(const std::string& name) const {
  std::vector<std::string> out;
  for (const auto& l : locations_) {
    if (l.name != name) continue;
    for (const auto& [id, o] : objects_) {
      if (l.contains(o.wireframe.translation())) out.push_back(id);
    }
  }
  return out;
}

std::optional<Eigen::Isometry3d> WorldSnapshot::wireframe_pose(const std::string& id) const {
  const auto it = objects_.find(id);
  if (it == objects_.end()) return std::nullopt;
  return it->second.wireframe;
}

std::optional<double> WorldSnapshot::welding_gap(const std::string& a, const std::string& b) const {
  const auto x = objects_.find(a), y = objects_.find(b);
  if (x == objects_.end() || y == objects_.end()) return std::nullopt;
  // Wireframes in each other's place (their inscribed spheres meet) are not a pair: the solids
  // cannot both be there.
  const auto& [fa, fb] = std::pair{x->second, y->second};
  const double apart = (fa.wireframe * fa.box.center - fb.wireframe * fb.box.center).norm();
  if (apart < (fa.box.size_m.minCoeff() + fb.box.size_m.minCoeff()) / 2) return std::nullopt;
  std::optional<double> gap;
  for (const auto& p : x->second.welding_spots) {
    for (const auto& q : y->second.welding_spots) {
      const double d = (x->second.wireframe * p - y->second.wireframe * q).norm();
      if (!gap || d < *gap) gap = d;
    }
  }
  return gap;
}

std::vector<std::string> WorldSnapshot::objects_at(const std::string& name) const {
  const auto it = blocking_.find(name);
  return it == blocking_.end() ? std::vector<std::string>{} : it->second;
}

bool WorldSnapshot::inside_workspace(const std::string& robot, const Eigen::Vector3d& point) const {
  const auto it = robots_.find(robot);
  if (it == robots_.end()) return false;
  // A fixed seed: the same question always gets the same answer.
  std::mt19937_64 rng(1);
  return it->second.model->can_reach_point(it->second.base.inverse() * point, rng);
}

bool WorldSnapshot::can_reach(const std::string& robot, const Eigen::Isometry3d& pose) const {
  const auto it = robots_.find(robot);
  if (it == robots_.end()) return false;
  std::mt19937_64 rng(1);
  const auto& r = it->second;
  return r.model->inverse(r.base.inverse() * pose, r.q, rng).has_value();
}

std::optional<Eigen::Isometry3d> WorldSnapshot::object_pose(const std::string& id) const {
  const auto it = objects_.find(id);
  if (it == objects_.end()) return std::nullopt;
  return it->second.solid;
}

std::optional<Eigen::Isometry3d> WorldSnapshot::tool_pose(const std::string& robot) const {
  const auto it = robots_.find(robot);
  if (it == robots_.end()) return std::nullopt;
  return it->second.tool;
}

std::optional<std::string> WorldSnapshot::held_by(const std::string& robot) const {
  const auto it = robots_.find(robot);
  if (it == robots_.end()) return std::nullopt;
  return it->second.holding;
}

}  // namespace mrs::sim
