#include "mrs/sim/workcell.hpp"

#include <fmt/format.h>

#include <ode/ode.h>

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

#include "workcell_impl.hpp"

namespace mrs::sim {

Workcell::Workcell(std::uint64_t seed) : impl_(std::make_unique<Impl>()) {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  // dWorldQuickStep would reshuffle constraints from ODE's process-wide generator; seed it per
  // workcell anyway so that nothing random depends on what ran before.
  dRandSetSeed(static_cast<unsigned long>(seed));
  impl_->world = dWorldCreate();
  dWorldSetGravity(impl_->world, 0, 0, -9.81);
  dWorldSetERP(impl_->world, 0.2);
  dWorldSetCFM(impl_->world, 1e-7);
  // Objects at rest sleep (ODE's auto-disable, default thresholds): a resting part costs the
  // solver nothing until something touches it, moves it or lets it go.
  dWorldSetAutoDisableFlag(impl_->world, 1);
  // Keep the stepper's working memory between steps instead of resizing it as islands change.
  const dWorldStepReserveInfo reserve{sizeof(dWorldStepReserveInfo), 2.0f, 1U << 22};
  dWorldSetStepMemoryReservationPolicy(impl_->world, &reserve);
  impl_->space = dSimpleSpaceCreate(nullptr);  // a list of geoms: Impl::collide pairs them
  impl_->contacts = dJointGroupCreate(0);
  impl_->floor = dCreatePlane(impl_->space, 0, 0, 1, 0);
  dGeomSetData(impl_->floor, &impl_->floor_info);
}

Workcell::~Workcell() {
  dJointGroupDestroy(impl_->contacts);
  dSpaceDestroy(impl_->space);  // destroys the geoms in it
  dWorldDestroy(impl_->world);  // destroys the bodies
}

core::Status Workcell::add_object(const std::string& id, const Eigen::Vector3d& size_m,
                                  double mass_kg, const Eigen::Isometry3d& pose) {
  ObjectSpec spec;
  spec.size_m = size_m;
  spec.mass_kg = mass_kg;
  return add_object(id, spec, pose);
}

const Workcell::ObjectSpec& Workcell::spec(const std::string& id) const {
  return impl_->object(id).spec;
}

std::vector<Workcell::GripPoint> Workcell::grip_points_world(const std::string& id) const {
  const auto& o = impl_->object(id);
  const Eigen::Isometry3d pose = pose_of(o.body);
  std::vector<GripPoint> out;
  for (const auto& g : o.spec.grip_points) out.push_back({g.name, pose * g.pose});
  return out;
}

core::Status Workcell::add_object(const std::string& id, const ObjectSpec& spec,
                                  const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d& size_m = spec.size_m;
  const double mass_kg = spec.mass_kg;
  if (impl_->objects.count(id)) return fail("object '" + id + "' exists already");
  if (mass_kg <= 0 || (size_m.array() <= 0).any()) {
    return fail("object '" + id + "' needs a positive mass and size");
  }
  Impl::Object o;
  o.body = dBodyCreate(impl_->world);
  dMass m;
  dMassSetBoxTotal(&m, mass_kg, size_m.x(), size_m.y(), size_m.z());
  dBodySetMass(o.body, &m);
  dGeomID g = dCreateBox(impl_->space, size_m.x(), size_m.y(), size_m.z());
  dGeomSetBody(g, o.body);
  impl_->tag_object_geom(g, id);
  o.geoms.push_back({g, mass_kg, size_m});
  set_pose(o.body, pose);
  o.wireframe = pose;
  o.spec = spec;
  impl_->objects.emplace(id, std::move(o));
  return core::ok();
}

bool Workcell::has_object(const std::string& id) const { return impl_->objects.count(id) != 0; }

std::vector<std::string> Workcell::objects() const {
  std::vector<std::string> out;
  for (const auto& [id, o] : impl_->objects) out.push_back(id);
  return out;
}

Eigen::Isometry3d Workcell::solid_pose(const std::string& id) const {
  return pose_of(impl_->object(id).body);
}

Eigen::Isometry3d Workcell::wireframe_pose(const std::string& id) const {
  return impl_->object(id).wireframe;
}

void Workcell::set_wireframe_pose(const std::string& id, const Eigen::Isometry3d& pose) {
  impl_->object(id).wireframe = pose;
}

void Workcell::place(const std::string& id, const Eigen::Isometry3d& pose) {
  set_pose(impl_->object(id).body, pose);
  dBodyEnable(impl_->object(id).body);
  impl_->static_dirty = true;
}

std::vector<std::string> Workcell::objects_in(const Eigen::Isometry3d& center,
                                              const Eigen::Vector3d& size_m) const {
  return impl_->objects_in_boxes({{center, size_m}}).front();
}

std::vector<std::vector<std::string>> Workcell::objects_in_locations() const {
  std::vector<std::pair<Eigen::Isometry3d, Eigen::Vector3d>> boxes;
  for (const auto& l : impl_->locations) boxes.emplace_back(l.center, l.size_m);
  return impl_->objects_in_boxes(boxes);
}

bool Workcell::Location::contains(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d local = center.inverse() * point;
  return (local.cwiseAbs().array() <= (size_m / 2).array()).all();
}

core::Status Workcell::add_location(Location location) {
  for (const auto& l : impl_->locations) {
    if (l.name == location.name) return fail("location '" + location.name + "' exists already");
  }
  if ((location.size_m.array() <= 0).any()) {
    return fail("location '" + location.name + "' needs a positive size");
  }
  impl_->locations.push_back(std::move(location));
  return core::ok();
}

const std::vector<Workcell::Location>& Workcell::locations() const noexcept {
  return impl_->locations;
}

std::vector<std::string> Workcell::robots() const {
  std::vector<std::string> out;
  for (const auto& [id, r] : impl_->robots) out.push_back(id);
  return out;
}

std::vector<Workcell::ArmCapsule> Workcell::arm_capsules(const RobotModel& model) {
  // Wrist segments can be empty: a capsule only where it matters.
  const auto frames =
      model.segment_frames(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.dof())));
  std::vector<ArmCapsule> out;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Eigen::Vector3d p = frames[i].translation();
    const double length = (p - prev).norm();
    prev = p;
    if (length < 0.02) continue;
    out.push_back({i, i + 1 == frames.size() ? 0.03 : 0.05, length});
  }
  return out;
}

core::Status Workcell::add_robot(const std::string& id, std::shared_ptr<const RobotModel> model,
                                 const Eigen::Isometry3d& base) {
  if (impl_->robots.count(id)) return fail("robot '" + id + "' exists already");
  Impl::Robot r;
  r.q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model->dof()));
  r.model = std::move(model);
  r.base = base;
  const auto names = r.model->segment_names();
  int ordinal = 0;  // links count along the capsules: a wrist's empty segments are no distance
  for (const auto& c : arm_capsules(*r.model)) {
    Impl::ArmLink l;
    // A geom without a body: ODE's stepper never sees the arms (they are placed, not simulated).
    l.geom = dCreateCapsule(impl_->space, c.radius_m, std::max(c.length_m - 2 * c.radius_m, 1e-3));
    l.segment = static_cast<int>(c.segment);
    l.length = c.length_m;
    const bool tool = c.segment + 1 == names.size();
    l.info = std::make_unique<Impl::GeomInfo>(Impl::GeomInfo{
        Impl::GeomInfo::Kind::kArm, id, ordinal++, names[c.segment], tool, impl_->next_serial++});
    impl_->static_dirty = true;
    dGeomSetData(l.geom, l.info.get());
    r.links.push_back(std::move(l));
  }
  auto& placed = impl_->robots.emplace(id, std::move(r)).first->second;
  impl_->place_arm(placed);
  return core::ok();
}

void Workcell::set_joints(const std::string& robot, const Eigen::VectorXd& q) {
  auto& r = impl_->robot(robot);
  if (q.size() != r.q.size()) throw std::invalid_argument("joint vector of the wrong size");
  r.q = q;
  impl_->place_arm(r);
  impl_->follow_tool(r);
}

const Eigen::VectorXd& Workcell::joints(const std::string& robot) const {
  return impl_->robot(robot).q;
}

Eigen::Isometry3d Workcell::tool_pose(const std::string& robot) const {
  return impl_->tool(impl_->robot(robot));
}

const RobotModel& Workcell::model(const std::string& robot) const {
  return *impl_->robot(robot).model;
}

std::shared_ptr<const RobotModel> Workcell::shared_model(const std::string& robot) const {
  return impl_->robot(robot).model;
}

const Eigen::Isometry3d& Workcell::base(const std::string& robot) const {
  return impl_->robot(robot).base;
}

core::Status Workcell::grasp(const std::string& robot, const std::string& object) {
  auto& r = impl_->robot(robot);
  if (r.holding) return fail(robot + " already holds " + *r.holding);
  if (!impl_->objects.count(object)) return fail("no object '" + object + "' to grasp");
  for (const auto& [id, other] : impl_->robots) {
    if (other.holding == object) return fail(object + " is held by " + id);
  }
  auto& o = impl_->object(object);
  // The gripper closes on what is there: the tool must be at the object (a part moved away by
  // hand since the plan was made is not grasped from where it was).
  const Box box = bounding_box(object);
  const Eigen::Vector3d at = pose_of(o.body).inverse() * impl_->tool(r).translation();
  const Eigen::Vector3d outside =
      ((at - box.center).cwiseAbs() - box.size_m / 2).cwiseMax(Eigen::Vector3d::Zero());
  if (outside.norm() > kGraspReach) {
    return fail(fmt::format("the gripper of {} is {:.3f} m from {}: nothing to grasp there", robot,
                            outside.norm(), object));
  }
  r.holding = object;
  r.held_relative = impl_->tool(r).inverse() * pose_of(o.body);
  dBodySetKinematic(o.body);
  return core::ok();
}

core::Status Workcell::release(const std::string& robot) {
  auto& r = impl_->robot(robot);
  if (!r.holding) return fail(robot + " holds nothing");
  dBodySetDynamic(impl_->object(*r.holding).body);
  dBodyEnable(impl_->object(*r.holding).body);
  r.holding.reset();
  return core::ok();
}

std::optional<std::string> Workcell::held_by(const std::string& robot) const {
  return impl_->robot(robot).holding;
}

std::vector<std::string> Workcell::parts_of(const std::string& composite) const {
  return impl_->object(composite).parts;
}

std::vector<Eigen::Isometry3d> Workcell::part_poses(const std::string& composite) const {
  const auto& o = impl_->object(composite);
  std::vector<Eigen::Isometry3d> out;
  for (const auto& f : o.part_frames) out.push_back(pose_of(o.body) * f);
  return out;
}

const std::vector<Workcell::Collision>& Workcell::collisions() const noexcept {
  return impl_->collisions;
}

bool Workcell::at_rest() const {
  for (const auto& [id, o] : impl_->objects) {
    if (dBodyIsKinematic(o.body) || !dBodyIsEnabled(o.body)) continue;
    const dReal* v = dBodyGetLinearVel(o.body);
    const dReal* w = dBodyGetAngularVel(o.body);
    if (std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]) > 1e-3) return false;
    if (std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2]) > 1e-2) return false;
  }
  return true;
}

void Workcell::skip_to(double t_s) {
  if (t_s > time_s_) time_s_ = t_s;
}

Workcell::Box Workcell::bounding_box(const std::string& id) const {
  const auto& o = impl_->object(id);
  const Eigen::Isometry3d to_local = pose_of(o.body).inverse();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& g : o.geoms) {
    const Eigen::Isometry3d local = to_local * geom_world_pose(g.geom);
    const Eigen::Vector3d h = local.linear().cwiseAbs() * (g.size_m / 2);
    lo = lo.cwiseMin(local.translation() - h);
    hi = hi.cwiseMax(local.translation() + h);
  }
  return {(lo + hi) / 2, hi - lo};
}

void Workcell::step(double dt_s) {
  impl_->follow_tools();
  impl_->collisions.clear();
  impl_->collide();
  dWorldStep(impl_->world, dt_s);
  dJointGroupEmpty(impl_->contacts);
  time_s_ += dt_s;
}

}  // namespace mrs::sim
