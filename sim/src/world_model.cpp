#include "mrs/sim/world_model.hpp"

namespace mrs::sim {

core::Status populate(Workcell& w, const core::WorkcellModel& model,
                      const std::map<std::string, std::shared_ptr<const RobotModel>>& robot_models,
                      const std::map<std::string, Eigen::VectorXd>& home) {
  for (const auto& r : model.robots) {
    auto m = robot_models.find(r.id);
    if (m == robot_models.end()) return core::Failure{core::Error{"no robot model for " + r.id}};
    if (auto s = w.add_robot(r.id, m->second, r.base); !s) return s;
    if (auto h = home.find(r.id); h != home.end()) w.set_joints(r.id, h->second);
  }
  for (const auto& o : model.objects) {
    Workcell::ObjectSpec spec;
    spec.kind = o.kind;
    spec.size_m = o.size_m;
    spec.mass_kg = o.mass_kg;
    for (const auto& g : o.grip_points) spec.grip_points.push_back({g.name, g.pose});
    for (const auto& s : o.welding_spots) spec.welding_spots.push_back(s.position);
    if (auto s = w.add_object(o.id, spec, o.pose); !s) return s;
  }
  for (const auto& l : model.locations) {
    if (auto s = w.add_location({l.name, l.kind, l.center, l.size_m}); !s) return s;
  }
  return core::ok();
}

core::WorkcellModel describe(const Workcell& w, const core::WorkcellModel& scenario,
                             std::map<std::string, core::ObjectSpec>& composites) {
  core::WorkcellModel out;
  out.locations = scenario.locations;
  out.robots = scenario.robots;
  for (auto& r : out.robots) {
    r.tool_pose = w.tool_pose(r.id);
    r.holding = w.held_by(r.id);
  }
  auto spec_of = [&](const std::string& id) -> const core::ObjectSpec* {
    if (const auto* o = scenario.object(id)) return o;
    auto it = composites.find(id);
    return it == composites.end() ? nullptr : &it->second;
  };
  for (const auto& id : w.objects()) {
    core::ObjectSpec o;
    if (const auto* known = spec_of(id)) {
      o = *known;
    } else {
      // A composite the simulation made, from its parts as they were welded.
      const auto parts = w.parts_of(id);
      const auto poses = w.part_poses(id);
      const auto* a = parts.size() == 2 ? spec_of(parts[0]) : nullptr;
      const auto* b = parts.size() == 2 ? spec_of(parts[1]) : nullptr;
      if (a && b) {
        o = core::compose(id, *a, poses[0], *b, poses[1]);
      } else {  // parts the model never described: the composite's box alone
        o.id = id;
        o.kind = core::kCompositeKind;
        o.parts = parts;
        o.size_m = w.bounding_box(id).size_m;
      }
      o.weld_gap_m = w.spec(id).weld_gap_m;  // the simulation's record of the weld it made
      composites[id] = o;
    }
    Eigen::Isometry3d solid = w.solid_pose(id);
    Eigen::Isometry3d wire = w.wireframe_pose(id);
    if (!o.parts.empty()) {
      // The model centres a composite's box on its pose; the body's origin is its centre of mass.
      const Eigen::Vector3d c = w.bounding_box(id).center;
      solid = solid * Eigen::Translation3d(c);
      wire = wire * Eigen::Translation3d(c);
    }
    o.pose = solid;
    o.wireframe = wire;
    out.objects.push_back(std::move(o));
  }
  return out;
}

}  // namespace mrs::sim
