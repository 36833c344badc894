#pragma once

// The workcell's state behind `Workcell` (ODE bodies and geoms, robots, the collision broad
// phase), shared by workcell.cpp and weld.cpp. Internal to the simulation library.

#include <ode/ode.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "capsule_rotation.hpp"
#include "mrs/sim/workcell.hpp"

namespace mrs::sim {
namespace ode {

inline Eigen::Isometry3d pose_of(dBodyID b) {
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);  // w, x, y, z
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  out.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return out;
}

inline void set_pose(dBodyID b, const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(b, pose.translation().x(), pose.translation().y(), pose.translation().z());
  dBodySetQuaternion(b, dq);
  dBodySetLinearVel(b, 0, 0, 0);
  dBodySetAngularVel(b, 0, 0, 0);
}

inline Eigen::Isometry3d geom_world_pose(dGeomID g) {
  const dReal* p = dGeomGetPosition(g);
  dQuaternion q;
  dGeomGetQuaternion(g, q);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  out.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return out;
}

inline core::Status fail(std::string message) {
  return core::Failure{core::Error{std::move(message)}};
}

}  // namespace ode

using ode::fail;
using ode::geom_world_pose;
using ode::pose_of;
using ode::set_pose;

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
    std::vector<Eigen::Vector3d> origins;  // each segment's end in the world, set by place_arm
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
    // The frames' origins in the world, the chain walked once from the base (a product of
    // whole transforms per link was most of a step's time in a thirty-robot cell).
    r.tool = r.model->segment_origins(r.base, r.q, r.origins);
    for (auto& l : r.links) {
      const auto seg = static_cast<std::size_t>(l.segment);
      const Eigen::Vector3d& a = seg == 0 ? r.base.translation() : r.origins[seg - 1];
      const Eigen::Vector3d& b = r.origins[seg];
      const Eigen::Vector3d at = (a + b) / 2;
      dQuaternion dq;
      capsule_rotation(b - a, dq);
      dGeomSetPosition(l.geom, at.x(), at.y(), at.z());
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

}  // namespace mrs::sim
