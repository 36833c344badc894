#include "mrs/sim/workcell.hpp"

#include <fmt/format.h>

#include <ode/ode.h>

#include "mrs/core/workcell_model.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

namespace mrs::sim {
namespace {

Eigen::Isometry3d pose_of(dBodyID b) {
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);  // w, x, y, z
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  out.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return out;
}

void set_pose(dBodyID b, const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(b, pose.translation().x(), pose.translation().y(), pose.translation().z());
  dBodySetQuaternion(b, dq);
  dBodySetLinearVel(b, 0, 0, 0);
  dBodySetAngularVel(b, 0, 0, 0);
}

Eigen::Isometry3d geom_world_pose(dGeomID g) {
  const dReal* p = dGeomGetPosition(g);
  dQuaternion q;
  dGeomGetQuaternion(g, q);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  out.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return out;
}

core::Status fail(std::string message) { return core::Failure{core::Error{std::move(message)}}; }

}  // namespace

struct Workcell::Impl {
  // What a geom is, for the collision filter (set as the geom's ODE data).
  struct GeomInfo {
    enum class Kind { kFloor, kObject, kArm } kind;
    std::string owner;  // object id or robot id
    int link = -1;      // the capsule's place along its arm (0 at the base)
    std::string link_name;
    bool tool = false;
    std::uint64_t serial = 0;  // creation order: the order pairs are handled in
    std::uint64_t moving = 0;  // the collide() call that last found it moving
  };
  struct ArmLink {
    dGeomID geom;  // no body
    int segment;   // index into the chain's segment frames
    double length;
    std::unique_ptr<GeomInfo> info;
  };
  struct Part {
    dGeomID geom;
    double mass_kg;
    Eigen::Vector3d size_m;
  };
  struct Object {
    dBodyID body = nullptr;
    std::vector<Part> geoms;
    Eigen::Isometry3d wireframe = Eigen::Isometry3d::Identity();
    std::vector<std::string> parts;              // for composites
    std::vector<Eigen::Isometry3d> part_frames;  // each part's object frame, in the body's frame
    Workcell::ObjectSpec spec;
  };
  struct Robot {
    std::vector<ArmLink> links;
    std::shared_ptr<const RobotModel> model;
    Eigen::Isometry3d base;
    Eigen::VectorXd q;
    std::optional<std::string> holding;
    bool moved = true;  // its arm was placed since the last collide()
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  // world frame, set by place_arm
    Eigen::Isometry3d held_relative = Eigen::Isometry3d::Identity();  // tool^-1 * object
  };

  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dGeomID floor = nullptr;
  std::map<std::string, Object> objects;  // ordered: deterministic iteration
  std::map<std::string, Robot> robots;
  std::vector<Collision> collisions;
  std::vector<Location> locations;
  GeomInfo floor_info{GeomInfo::Kind::kFloor, "", -1, "", false};
  std::map<dGeomID, std::unique_ptr<GeomInfo>> object_info;

  std::uint64_t next_serial = 1;  // the floor is 0
  void tag_object_geom(dGeomID g, const std::string& id) {
    auto info = std::make_unique<GeomInfo>(
        GeomInfo{GeomInfo::Kind::kObject, id, -1, "", false, next_serial++});
    static_dirty = true;
    dGeomSetData(g, info.get());
    object_info[g] = std::move(info);
  }

  // Puts each link capsule between the origins of consecutive segment frames.
  void place_arm(Robot& r) {
    r.moved = true;
    const auto frames = r.model->segment_frames(r.q);
    r.tool = r.base * frames.back();  // the whole chain: RobotModel::forward(q)
    for (auto& l : r.links) {
      const Eigen::Vector3d a =
          (r.base * (l.segment == 0 ? Eigen::Isometry3d::Identity()
                                    : frames[static_cast<std::size_t>(l.segment - 1)]))
              .translation();
      const Eigen::Vector3d b =
          (r.base * frames[static_cast<std::size_t>(l.segment)]).translation();
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = (a + b) / 2;
      pose.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized())
              .toRotationMatrix();
      const Eigen::Quaterniond q(pose.linear());
      const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
      dGeomSetPosition(l.geom, pose.translation().x(), pose.translation().y(),
                       pose.translation().z());
      dGeomSetQuaternion(l.geom, dq);
    }
  }

  Object& object(const std::string& id) {
    auto it = objects.find(id);
    if (it == objects.end()) throw std::invalid_argument("unknown object '" + id + "'");
    return it->second;
  }
  const Object& object(const std::string& id) const { return const_cast<Impl*>(this)->object(id); }
  Robot& robot(const std::string& id) {
    auto it = robots.find(id);
    if (it == robots.end()) throw std::invalid_argument("unknown robot '" + id + "'");
    return it->second;
  }
  const Robot& robot(const std::string& id) const { return const_cast<Impl*>(this)->robot(id); }

  static const Eigen::Isometry3d& tool(const Robot& r) { return r.tool; }

  // A weld's steps (Workcell::weld).
  /// How far apart the nearest welding spots of `a` and `b` are, where they stand.
  [[nodiscard]] double weld_gap(const Object& a, const Object& b) const;
  /// One body of both parts' boxes, where they stand, its origin at their centre of mass.
  Object merge_bodies(Object& oa, Object& ob, const std::string& composite);
  /// The robots that held `a` or `b` now hold the composite `c`.
  void hand_over(const std::string& a, const std::string& b, const std::string& composite,
                 const Object& c);

  // Held objects are kinematic: they go exactly where the tool takes them.
  void follow_tool(const Robot& r) {
    if (r.holding) set_pose(objects.at(*r.holding).body, tool(r) * r.held_relative);
  }
  void follow_tools() {
    for (const auto& [id, r] : robots) follow_tool(r);
  }

  bool holds(const std::string& robot, const std::string& object) const {
    const auto it = robots.find(robot);
    return it != robots.end() && it->second.holding == object;
  }

  // Broad phase. New contacts need something that moves: the arms placed since the last
  // step, awake bodies, and what a moving arm holds. Those are tested against each other and
  // against an index of everything else (sorted along x, rebuilt only when what moves changes,
  // since nothing in it has moved), and the pairs are handled in the order of the geoms'
  // creation, so the same world gives the same contacts run after run. An idle arm makes no
  // contacts (arms only report collisions, for the moves they stop) and costs nothing.
  struct Aabb {
    dGeomID geom;
    std::uint64_t serial;
    dReal box[6];  // min x, max x, min y, max y, min z, max z
  };
  std::vector<Aabb> moving_geoms, static_index;
  std::vector<std::uint64_t> moving_serials, last_moving_serials;
  double static_max_dx = 0;
  bool static_dirty = true;
  std::uint64_t collide_calls = 0;
  struct Candidate {
    std::uint64_t lo, hi;
    dGeomID a, b;
  };
  std::vector<Candidate> candidates;

  static GeomInfo* info_of(dGeomID g) { return static_cast<GeomInfo*>(dGeomGetData(g)); }
  static bool overlap(const dReal* a, const dReal* b) {
    return !(b[0] > a[1] || a[0] > b[1] || b[2] > a[3] || a[2] > b[3] || b[4] > a[5] ||
             a[4] > b[5]);
  }
  void add_moving(dGeomID g) {
    if (!dGeomIsEnabled(g)) return;
    auto* info = info_of(g);
    info->moving = collide_calls;
    Aabb a{g, info->serial, {}};
    dGeomGetAABB(g, a.box);
    moving_geoms.push_back(a);
    moving_serials.push_back(info->serial);
  }
  void rebuild_static_index() {
    static_index.clear();
    static_max_dx = 0;
    const int n = dSpaceGetNumGeoms(space);
    for (int i = 0; i < n; ++i) {
      const dGeomID g = dSpaceGetGeom(space, i);
      if (g == floor || !dGeomIsEnabled(g)) continue;
      auto* info = info_of(g);
      if (info->moving == collide_calls) continue;
      Aabb a{g, info->serial, {}};
      dGeomGetAABB(g, a.box);
      static_max_dx = std::max(static_max_dx, static_cast<double>(a.box[1] - a.box[0]));
      static_index.push_back(a);
    }
    std::sort(static_index.begin(), static_index.end(), [](const Aabb& x, const Aabb& y) {
      return x.box[0] != y.box[0] ? x.box[0] < y.box[0] : x.serial < y.serial;
    });
    static_dirty = false;
  }
  void candidate(const Aabb& x, const Aabb& y) {
    const dBodyID bx = dGeomGetBody(x.geom), by = dGeomGetBody(y.geom);
    if (bx && bx == by) return;
    if (x.serial < y.serial) {
      candidates.push_back({x.serial, y.serial, x.geom, y.geom});
    } else {
      candidates.push_back({y.serial, x.serial, y.geom, x.geom});
    }
  }
  void collide() {
    ++collide_calls;
    moving_geoms.clear();
    moving_serials.clear();
    std::vector<const std::string*> carried;  // held by an arm that moved (few)
    for (auto& [id, r] : robots) {
      if (!r.moved) continue;
      for (auto& l : r.links) add_moving(l.geom);
      if (r.holding) carried.push_back(&*r.holding);
      r.moved = false;
    }
    for (auto& [object_id, o] : objects) {
      const std::string& id = object_id;  // a structured binding cannot be captured by clang 14
      const bool moves = dBodyIsKinematic(o.body)
                             ? std::any_of(carried.begin(), carried.end(),
                                           [&](const std::string* h) { return *h == id; })
                             : dBodyIsEnabled(o.body) != 0;
      if (!moves) continue;
      for (auto& part : o.geoms) add_moving(part.geom);
    }
    std::sort(moving_serials.begin(), moving_serials.end());
    if (static_dirty || moving_serials != last_moving_serials) {
      rebuild_static_index();
      last_moving_serials = moving_serials;
    }
    candidates.clear();
    // The floor, with each moving geom.
    for (const auto& a : moving_geoms) candidates.push_back({0, a.serial, floor, a.geom});
    // Moving with moving.
    std::sort(moving_geoms.begin(), moving_geoms.end(), [](const Aabb& x, const Aabb& y) {
      return x.box[0] != y.box[0] ? x.box[0] < y.box[0] : x.serial < y.serial;
    });
    for (std::size_t i = 0; i < moving_geoms.size(); ++i) {
      for (std::size_t j = i + 1;
           j < moving_geoms.size() && moving_geoms[j].box[0] <= moving_geoms[i].box[1]; ++j) {
        if (overlap(moving_geoms[i].box, moving_geoms[j].box))
          candidate(moving_geoms[i], moving_geoms[j]);
      }
    }
    // Moving with the rest: those whose min x lies within reach of this one's x range.
    for (const auto& a : moving_geoms) {
      auto it = std::lower_bound(static_index.begin(), static_index.end(), a.box[0] - static_max_dx,
                                 [](const Aabb& x, double v) { return x.box[0] < v; });
      for (; it != static_index.end() && it->box[0] <= a.box[1]; ++it) {
        if (overlap(a.box, it->box)) candidate(a, *it);
      }
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
      return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
    });
    for (const auto& c : candidates) near_callback(this, c.a, c.b);
  }

  // The objects whose geoms overlap each box (centre, size), by id: one pass collects the
  // objects' bounding boxes sorted along x, then each box is tested against its neighbours only
  // (a probe geom outside any space, exactly, after the bounding boxes).
  std::vector<std::vector<std::string>> objects_in_boxes(
      const std::vector<std::pair<Eigen::Isometry3d, Eigen::Vector3d>>& boxes) const {
    struct Entry {
      dReal box[6];
      const std::string* id;
      dGeomID geom;
    };
    std::vector<Entry> geoms;
    double max_dx = 0;
    for (const auto& [id, o] : objects) {
      for (const auto& part : o.geoms) {
        Entry e{{}, &id, part.geom};
        dGeomGetAABB(part.geom, e.box);
        max_dx = std::max(max_dx, static_cast<double>(e.box[1] - e.box[0]));
        geoms.push_back(e);
      }
    }
    std::sort(geoms.begin(), geoms.end(),
              [](const Entry& a, const Entry& b) { return a.box[0] < b.box[0]; });
    std::vector<std::vector<std::string>> out;
    dGeomID probe = dCreateBox(nullptr, 1, 1, 1);
    for (const auto& [center, size] : boxes) {
      dGeomBoxSetLengths(probe, size.x(), size.y(), size.z());
      const Eigen::Quaterniond q(center.linear());
      const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
      dGeomSetPosition(probe, center.translation().x(), center.translation().y(),
                       center.translation().z());
      dGeomSetQuaternion(probe, dq);
      dReal box[6];
      dGeomGetAABB(probe, box);
      std::vector<std::string> in;
      auto it = std::lower_bound(geoms.begin(), geoms.end(), box[0] - max_dx,
                                 [](const Entry& e, double v) { return e.box[0] < v; });
      for (; it != geoms.end() && it->box[0] <= box[1]; ++it) {
        if (!overlap(box, it->box)) continue;
        dContactGeom c;
        if (dCollide(probe, it->geom, 1, &c, sizeof(dContactGeom)) > 0) in.push_back(*it->id);
      }
      std::sort(in.begin(), in.end());
      in.erase(std::unique(in.begin(), in.end()), in.end());
      out.push_back(std::move(in));
    }
    dGeomDestroy(probe);
    return out;
  }

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    auto* self = static_cast<Impl*>(data);
    const auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
    const auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
    using K = GeomInfo::Kind;
    if (ia->kind == K::kArm || ib->kind == K::kArm) {
      if (ia->kind != K::kArm) std::swap(ia, ib), std::swap(a, b);
      // ia is an arm link.
      if (ia->tool) return;  // the tool may touch what it works on
      if (ib->kind == K::kArm) {
        if (ib->tool) return;
        if (ia->owner == ib->owner && std::abs(ia->link - ib->link) <= 2) return;
      }
      if (ib->kind == K::kFloor && ia->link <= 1) return;
      if (ib->kind == K::kObject && self->holds(ia->owner, ib->owner)) return;
      dContactGeom c;
      if (dCollide(a, b, 1, &c, sizeof(dContactGeom)) == 0) return;
      std::string other = ib->kind == K::kArm     ? ib->owner + "/" + ib->link_name
                          : ib->kind == K::kFloor ? std::string("floor")
                                                  : ib->owner;
      self->collisions.push_back({ia->owner, ia->link_name, std::move(other)});
      return;
    }
    dBodyID ba = dGeomGetBody(a);
    dBodyID bb = dGeomGetBody(b);
    if (ba == bb) return;
    const bool a_static = !ba || dBodyIsKinematic(ba);
    const bool b_static = !bb || dBodyIsKinematic(bb);
    if (a_static && b_static) return;
    // Two sleeping bodies, or one asleep on the static floor: nothing to solve.
    const bool a_asleep = a_static || !dBodyIsEnabled(ba);
    const bool b_asleep = b_static || !dBodyIsEnabled(bb);
    if (a_asleep && b_asleep && !(ba && dBodyIsKinematic(ba)) && !(bb && dBodyIsKinematic(bb)))
      return;
    dContact contact[8];
    const int n = dCollide(a, b, 8, &contact[0].geom, sizeof(dContact));
    // A held (kinematic) object that touches a sleeping one wakes it: ODE wakes bodies through
    // contacts with awake dynamic bodies only.
    if (n > 0) {
      if (ba && !dBodyIsKinematic(ba) && !dBodyIsEnabled(ba)) dBodyEnable(ba);
      if (bb && !dBodyIsKinematic(bb) && !dBodyIsEnabled(bb)) dBodyEnable(bb);
    }
    for (int i = 0; i < n; ++i) {
      contact[i].surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
      contact[i].surface.mu = 0.9;
      contact[i].surface.soft_erp = 0.2;
      contact[i].surface.soft_cfm = 1e-6;
      dJointID j = dJointCreateContact(self->world, self->contacts, &contact[i]);
      dJointAttach(j, ba, bb);
    }
  }
};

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
