// Welding two parts into a composite (Workcell::weld): the physics of it. What the composite is
// for the cell's model (its frame, box, points) is core::compose.

#include <fmt/format.h>

#include <limits>
#include <string>
#include <vector>

#include "mrs/core/workcell_model.hpp"
#include "mrs/sim/workcell.hpp"
#include "workcell_impl.hpp"

namespace mrs::sim {

namespace {

/// A geom's offset from its body, set so that it stays at `world` in the cell.
void keep_geom_at(dGeomID g, const Eigen::Isometry3d& world) {
  const Eigen::Quaterniond q(world.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dGeomSetOffsetWorldPosition(g, world.translation().x(), world.translation().y(),
                              world.translation().z());
  dGeomSetOffsetWorldQuaternion(g, dq);
}

/// The mass of a box of `mass_kg` and `size_m` standing at `local` in a body's frame.
dMass box_mass(double mass_kg, const Eigen::Vector3d& size_m, const Eigen::Isometry3d& local) {
  dMass m;
  dMassSetBoxTotal(&m, mass_kg, size_m.x(), size_m.y(), size_m.z());
  dMatrix3 rot;
  const Eigen::Matrix3d lr = local.linear();
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) rot[i * 4 + k] = lr(i, k);
    rot[i * 4 + 3] = 0;
  }
  dMassRotate(&m, rot);
  dMassTranslate(&m, local.translation().x(), local.translation().y(), local.translation().z());
  return m;
}

}  // namespace

double Workcell::Impl::weld_gap(const Object& a, const Object& b) const {
  double gap = std::numeric_limits<double>::infinity();
  const Eigen::Isometry3d pa = pose_of(a.body), pb = pose_of(b.body);
  for (const auto& sa : a.spec.welding_spots) {
    for (const auto& sb : b.spec.welding_spots) gap = std::min(gap, (pa * sa - pb * sb).norm());
  }
  return gap;
}

Workcell::Impl::Object Workcell::Impl::merge_bodies(Object& oa, Object& ob,
                                                    const std::string& composite) {
  Object c;
  c.body = dBodyCreate(world);
  const Eigen::Isometry3d frame = pose_of(oa.body);
  set_pose(c.body, frame);
  dMass total;
  dMassSetZero(&total);
  for (auto* part : {&oa, &ob}) {
    for (const auto& g : part->geoms) {
      // Keep each box where it is in the world, now as part of the composite body.
      const Eigen::Isometry3d at = geom_world_pose(g.geom);
      dGeomSetBody(g.geom, c.body);
      object_info.at(g.geom)->owner = composite;
      keep_geom_at(g.geom, at);
      dMass m = box_mass(g.mass_kg, g.size_m, frame.inverse() * at);
      dMassAdd(&total, &m);
      c.geoms.push_back(g);
    }
  }
  // ODE wants the centre of mass at the body origin: shift the body, keep the geoms in place.
  const Eigen::Vector3d com(total.c[0], total.c[1], total.c[2]);
  dMassTranslate(&total, -com.x(), -com.y(), -com.z());
  Eigen::Isometry3d centred = frame;
  centred.translation() = frame * com;
  std::vector<Eigen::Isometry3d> keep;
  for (const auto& g : c.geoms) keep.push_back(geom_world_pose(g.geom));
  set_pose(c.body, centred);
  for (std::size_t i = 0; i < c.geoms.size(); ++i) keep_geom_at(c.geoms[i].geom, keep[i]);
  dBodySetMass(c.body, &total);
  c.wireframe = pose_of(c.body);
  return c;
}

core::Status Workcell::weld(const std::string& a, const std::string& b,
                            const std::string& composite) {
  if (a == b) return fail("cannot weld " + a + " to itself");
  if (!impl_->objects.count(a) || !impl_->objects.count(b)) {
    return fail("weld needs two existing objects (" + a + ", " + b + ")");
  }
  if (impl_->objects.count(composite)) return fail("object '" + composite + "' exists already");
  auto& oa = impl_->object(a);
  auto& ob = impl_->object(b);
  // The torch joins the parts where their welding spots meet: within the format's 1 cm, where
  // the parts are now (not where the plan meant them to be).
  for (const auto* part : {&oa, &ob}) {
    if (part->spec.welding_spots.empty())
      return fail((part == &oa ? a : b) + " has no welding spots");
  }
  const double gap = impl_->weld_gap(oa, ob);
  if (gap > kWeldContactM) {
    return fail(
        fmt::format("the welding spots of {} and {} are {:.1f} cm apart (a weld needs "
                    "them within {:.0f} cm)",
                    a, b, gap * 100, kWeldContactM * 100));
  }
  // Each part's object frame (its box's centre) as it stands, before its boxes change body.
  std::vector<Eigen::Isometry3d> part_frames;
  for (const auto& id : {a, b}) {
    part_frames.push_back(pose_of(impl_->object(id).body) *
                          Eigen::Translation3d(bounding_box(id).center));
  }
  Impl::Object c = impl_->merge_bodies(oa, ob, composite);
  c.parts = {a, b};
  // The composite keeps its parts' grip points and welding spots, now in its body's frame
  // (what a composite is for the cell's model: core::compose, from `part_poses`).
  const Eigen::Isometry3d to_c = pose_of(c.body).inverse();
  for (const auto& f : part_frames) c.part_frames.push_back(to_c * f);
  c.spec.kind = core::kCompositeKind;
  c.spec.weld_gap_m = gap;
  c.spec.mass_kg = oa.spec.mass_kg + ob.spec.mass_kg;
  for (const auto* part : {&oa, &ob}) {
    const Eigen::Isometry3d part_pose = pose_of(part->body);
    for (const auto& gp : part->spec.grip_points) {
      c.spec.grip_points.push_back({gp.name, to_c * part_pose * gp.pose});
    }
    for (const auto& ws : part->spec.welding_spots)
      c.spec.welding_spots.push_back(to_c * part_pose * ws);
  }
  impl_->hand_over(a, b, composite, c);
  dBodyDestroy(oa.body);
  dBodyDestroy(ob.body);
  impl_->objects.erase(a);
  impl_->objects.erase(b);
  impl_->objects.emplace(composite, std::move(c));
  impl_->static_dirty = true;
  return core::ok();
}

void Workcell::Impl::hand_over(const std::string& a, const std::string& b,
                               const std::string& composite, const Object& c) {
  // A robot that held a part now holds the composite.
  bool held = false;
  for (auto& [id, r] : robots) {
    if (r.holding == a || r.holding == b) {
      r.holding = composite;
      r.held_relative = tool(r).inverse() * pose_of(c.body);
      held = true;
    }
  }
  if (held) dBodySetKinematic(c.body);
}

}  // namespace mrs::sim
