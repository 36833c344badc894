#include "mrs/planner/projection.hpp"

#include <algorithm>
#include <cmath>

namespace mrs::planner {
namespace {

/// Half extents of the axis-aligned box around a box of `size` at `pose`.
Eigen::Vector3d half_extent(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size) {
  return pose.linear().cwiseAbs() * (size / 2);
}

}  // namespace

Projection::Projection(std::shared_ptr<const core::WorkcellModel> model)
    : model_(std::move(model)) {
  auto robot_ids = std::make_shared<std::unordered_map<std::string, int>>();
  auto object_ids = std::make_shared<std::unordered_map<std::string, int>>();
  for (const auto& r : model_->robots) {
    RobotState s;
    s.spec = &r;
    s.tool = r.tool_pose;
    robot_ids->emplace(r.id, static_cast<int>(robots_.size()));
    robots_.push_back(s);
  }
  std::vector<ObjectState> objects;
  for (const auto& o : model_->objects) {
    object_ids->emplace(o.id, static_cast<int>(objects.size()));
    objects.push_back({&o, o.pose, o.wireframe, true});
  }
  objects_.init(std::move(objects));
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const auto& held = model_->robots[i].holding;
    if (!held) continue;
    if (auto it = object_ids->find(*held); it != object_ids->end()) {
      const auto& o = objects_[static_cast<std::size_t>(it->second)];
      robots_[i].holding = it->second;
      robots_[i].grasp = robots_[i].tool.inverse() * o.pose;
      // Where it holds it: the grip point nearest its tool.
      double best = 1e9;
      for (const auto& g : o.spec->grip_points) {
        const double d = ((o.pose * g.pose).translation() - robots_[i].tool.translation()).norm();
        if (d < best) {
          best = d;
          robots_[i].grip_point = g.name;
        }
      }
    }
  }
  robot_ids_ = std::move(robot_ids);
  object_ids_ = std::move(object_ids);
  auto grid = std::make_shared<Grid>();
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const auto& o = objects_[i];
    const Eigen::Vector3d h = half_extent(o.pose, o.spec->size_m);
    const Eigen::Vector3d lo = o.pose.translation() - h, hi = o.pose.translation() + h;
    for (long ix = static_cast<long>(std::floor(lo.x() / grid->cell));
         ix <= static_cast<long>(std::floor(hi.x() / grid->cell)); ++ix) {
      for (long iy = static_cast<long>(std::floor(lo.y() / grid->cell));
           iy <= static_cast<long>(std::floor(hi.y() / grid->cell)); ++iy) {
        grid->cells[grid->key(ix, iy)].push_back(static_cast<int>(i));
      }
    }
  }
  grid_ = std::move(grid);
  moved_.assign(objects_.size(), 0);
}

template <typename F>
void Projection::near(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F&& visit) const {
  const double c = grid_->cell;
  std::vector<int> seen;
  for (long ix = static_cast<long>(std::floor(lo.x() / c));
       ix <= static_cast<long>(std::floor(hi.x() / c)); ++ix) {
    for (long iy = static_cast<long>(std::floor(lo.y() / c));
         iy <= static_cast<long>(std::floor(hi.y() / c)); ++iy) {
      auto it = grid_->cells.find(grid_->key(ix, iy));
      if (it == grid_->cells.end()) continue;
      for (int i : it->second) {
        if (moved_[static_cast<std::size_t>(i)] ||
            std::find(seen.begin(), seen.end(), i) != seen.end())
          continue;
        seen.push_back(i);
        visit(i);
      }
    }
  }
  for (int i : moved_list_) visit(i);
}

void Projection::mark_moved(int object) {
  auto& m = moved_.at(static_cast<std::size_t>(object));
  if (m) return;
  m = 1;
  moved_list_.push_back(object);
}

int Projection::robot_index(const std::string& id) const {
  auto it = robot_ids_->find(id);
  return it == robot_ids_->end() ? -1 : it->second;
}

int Projection::object_index(const std::string& id) const {
  int i = -1;
  if (auto it = object_ids_->find(id); it != object_ids_->end()) {
    i = it->second;
  } else if (auto m = made_ids_.find(id); m != made_ids_.end()) {
    i = m->second;
  }
  return i >= 0 && objects_[static_cast<std::size_t>(i)].exists ? i : -1;
}

std::vector<int> Projection::holders(int object) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    if (robots_[i].holding == object) out.push_back(static_cast<int>(i));
  }
  return out;
}

const core::GripPointSpec* Projection::grip_point(int object, const std::string& name) const {
  const auto& gps = objects_[static_cast<std::size_t>(object)].spec->grip_points;
  auto it = std::find_if(gps.begin(), gps.end(), [&](const auto& g) { return g.name == name; });
  return it == gps.end() ? nullptr : &*it;
}

namespace {
constexpr double kShrink = 0.005;
}  // namespace

bool Projection::overlap(const core::ObjectSpec& a, const Eigen::Isometry3d& pa,
                         const core::ObjectSpec& b, const Eigen::Isometry3d& pb) {
  const Eigen::Vector3d ha = half_extent(pa, a.size_m) - Eigen::Vector3d::Constant(kShrink);
  const Eigen::Vector3d hb = half_extent(pb, b.size_m) - Eigen::Vector3d::Constant(kShrink);
  const Eigen::Vector3d gap = (pb.translation() - pa.translation()).cwiseAbs();
  return (gap.array() < (ha + hb).array()).all();
}

std::vector<int> Projection::blockers(int object, const Eigen::Isometry3d& pose,
                                      bool include_fixed) const {
  const auto& me = objects_[static_cast<std::size_t>(object)];
  const Eigen::Vector3d mine =
      half_extent(pose, me.spec->size_m) - Eigen::Vector3d::Constant(kShrink);
  std::vector<int> out;
  near(pose.translation() - mine, pose.translation() + mine, [&](int i) {
    const auto& o = objects_[static_cast<std::size_t>(i)];
    if (i == object || !o.exists || (o.spec->fixed && !include_fixed)) return;
    if (overlap(*me.spec, pose, *o.spec, o.pose)) out.push_back(i);
  });
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> Projection::objects_in(const core::LocationSpec& loc, int except) const {
  std::vector<int> out;
  const Eigen::Vector3d h = half_extent(loc.center, loc.size_m);
  near(loc.center.translation() - h, loc.center.translation() + h, [&](int i) {
    const auto& o = objects_[static_cast<std::size_t>(i)];
    if (i == except || !o.exists || o.spec->fixed) return;
    if (loc.contains(o.pose.translation())) out.push_back(i);
  });
  std::sort(out.begin(), out.end());
  return out;
}

void Projection::move_tool(int robot, const Eigen::Isometry3d& tool) {
  auto& r = robots_.at(static_cast<std::size_t>(robot));
  r.tool = tool;
  if (r.holding >= 0) {
    objects_.edit(static_cast<std::size_t>(r.holding)).pose = tool * r.grasp;
    mark_moved(r.holding);
  }
}

void Projection::grasp(int robot, int object, const std::string& grip_point) {
  auto& r = robots_.at(static_cast<std::size_t>(robot));
  r.holding = object;
  r.grip_point = grip_point;
  r.grasp = r.tool.inverse() * objects_[static_cast<std::size_t>(object)].pose;
}

void Projection::release(int robot) {
  auto& r = robots_.at(static_cast<std::size_t>(robot));
  r.holding = -1;
  r.grip_point.clear();
}

int Projection::weld(int a, int b, const std::string& id) {
  const ObjectState oa = objects_[static_cast<std::size_t>(a)];
  const ObjectState ob = objects_[static_cast<std::size_t>(b)];
  // The planned weld's record: where the plan puts the parts (`weld_gap_m`, the planned gap).
  auto spec =
      std::make_shared<core::ObjectSpec>(core::compose(id, *oa.spec, oa.pose, *ob.spec, ob.pose));
  const Eigen::Isometry3d frame = spec->pose;
  objects_.edit(static_cast<std::size_t>(a)).exists = false;
  objects_.edit(static_cast<std::size_t>(b)).exists = false;
  const int c = static_cast<int>(objects_.size());
  objects_.push_back({spec.get(), frame, frame, true});
  moved_.push_back(0);
  mark_moved(c);
  made_ids_[id] = c;
  made_.push_back(std::move(spec));
  for (auto& r : robots_) {
    if (r.holding == a || r.holding == b) {
      const auto& part = objects_[static_cast<std::size_t>(r.holding)];
      r.grip_point = part.spec->id + "/" + r.grip_point;
      r.holding = c;
      r.grasp = r.tool.inverse() * frame;
    }
  }
  return c;
}

}  // namespace mrs::planner
