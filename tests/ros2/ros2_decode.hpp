#pragma once

// The ROS 2 messages the session publishes (docs/ros2.md), decoded from their CDR bytes by
// hand, field by field as the ROS 2 Humble definitions give them.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/cdr_reader.hpp"

namespace mrs::testing::wire {

struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  [[nodiscard]] double seconds() const { return sec + nanosec * 1e-9; }
};
// builtin_interfaces/Time and Duration: int32 sec, uint32 nanosec.
inline Time time(CdrReader& r) {
  Time t;
  t.sec = r.i32();
  t.nanosec = r.u32();
  return t;
}
struct Header {
  Time stamp;
  std::string frame_id;
};
// std_msgs/Header: builtin_interfaces/Time stamp, string frame_id.
inline Header header(CdrReader& r) {
  Header h;
  h.stamp = time(r);
  h.frame_id = r.string();
  return h;
}
inline void finished(const CdrReader& r) {
  if (!r.at_end()) throw std::runtime_error("bytes after the message");
}

// rosgraph_msgs/Clock: builtin_interfaces/Time clock.
inline Time clock(const std::vector<std::uint8_t>& b) {
  CdrReader r(b);
  const auto t = time(r);
  finished(r);
  return t;
}

// std_msgs/String: string data.
inline std::string string(const std::vector<std::uint8_t>& b) {
  CdrReader r(b);
  auto s = r.string();
  finished(r);
  return s;
}

struct JointState {
  Header header;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};
// sensor_msgs/JointState: Header header, string[] name, float64[] position, velocity, effort.
inline JointState joint_state(const std::vector<std::uint8_t>& b) {
  CdrReader r(b);
  JointState j;
  j.header = header(r);
  for (std::uint32_t n = r.u32(), i = 0; i < n; ++i) j.name.push_back(r.string());
  for (auto* v : {&j.position, &j.velocity, &j.effort}) {
    for (std::uint32_t n = r.u32(), i = 0; i < n; ++i) v->push_back(r.f64());
  }
  finished(r);
  return j;
}

struct Transform {
  Header header;
  std::string child_frame_id;
  std::array<double, 3> translation{};
  std::array<double, 4> rotation{};  // x, y, z, w
};
// tf2_msgs/TFMessage: geometry_msgs/TransformStamped[] transforms; TransformStamped: Header
// header, string child_frame_id, Transform transform; Transform: Vector3 translation (float64
// x, y, z), Quaternion rotation (float64 x, y, z, w).
inline std::vector<Transform> tf_message(const std::vector<std::uint8_t>& b) {
  CdrReader r(b);
  std::vector<Transform> out;
  for (std::uint32_t n = r.u32(), i = 0; i < n; ++i) {
    Transform t;
    t.header = header(r);
    t.child_frame_id = r.string();
    for (auto& v : t.translation) v = r.f64();
    for (auto& v : t.rotation) v = r.f64();
    out.push_back(std::move(t));
  }
  finished(r);
  return out;
}

struct Marker {
  Header header;
  std::string ns;
  std::int32_t id = 0, type = 0, action = 0;
  std::array<double, 3> position{};
  std::array<double, 4> orientation{};
  std::array<double, 3> scale{};
  std::array<float, 4> color{};
  Time lifetime;
  bool frame_locked = false;
  std::vector<std::array<double, 3>> points;
  std::size_t colors = 0;
  std::string texture_resource, texture_format, text, mesh_resource, mesh_filename;
  std::size_t uv_coordinates = 0, texture_bytes = 0, mesh_bytes = 0;
  bool mesh_use_embedded_materials = false;
};
// visualization_msgs/MarkerArray: Marker[] markers. Marker (Humble): Header header, string ns,
// int32 id, int32 type, int32 action, geometry_msgs/Pose pose (Point position: float64 x, y,
// z; Quaternion orientation: float64 x, y, z, w), geometry_msgs/Vector3 scale, std_msgs/
// ColorRGBA color (float32 r, g, b, a), builtin_interfaces/Duration lifetime, bool
// frame_locked, geometry_msgs/Point[] points, std_msgs/ColorRGBA[] colors, string
// texture_resource, sensor_msgs/CompressedImage texture (Header header, string format, uint8[]
// data), UVCoordinate[] uv_coordinates (float32 u, v), string text, string mesh_resource,
// MeshFile mesh_file (string filename, uint8[] data), bool mesh_use_embedded_materials.
inline std::vector<Marker> marker_array(const std::vector<std::uint8_t>& b) {
  CdrReader r(b);
  std::vector<Marker> out;
  for (std::uint32_t n = r.u32(), i = 0; i < n; ++i) {
    Marker m;
    m.header = header(r);
    m.ns = r.string();
    m.id = r.i32();
    m.type = r.i32();
    m.action = r.i32();
    for (auto& v : m.position) v = r.f64();
    for (auto& v : m.orientation) v = r.f64();
    for (auto& v : m.scale) v = r.f64();
    for (auto& v : m.color) v = r.f32();
    m.lifetime = time(r);
    m.frame_locked = r.boolean();
    for (std::uint32_t k = r.u32(), j = 0; j < k; ++j) {
      std::array<double, 3> p{};
      for (auto& v : p) v = r.f64();
      m.points.push_back(p);
    }
    m.colors = r.u32();
    for (std::size_t j = 0; j < m.colors * 4; ++j) (void)r.f32();
    m.texture_resource = r.string();
    (void)header(r);
    m.texture_format = r.string();
    m.texture_bytes = r.u32();
    (void)r.octets(m.texture_bytes);
    m.uv_coordinates = r.u32();
    for (std::size_t j = 0; j < m.uv_coordinates * 2; ++j) (void)r.f32();
    m.text = r.string();
    m.mesh_resource = r.string();
    m.mesh_filename = r.string();
    m.mesh_bytes = r.u32();
    (void)r.octets(m.mesh_bytes);
    m.mesh_use_embedded_materials = r.boolean();
    out.push_back(std::move(m));
  }
  finished(r);
  return out;
}

}  // namespace mrs::testing::wire
