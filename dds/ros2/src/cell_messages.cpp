#include "cell_messages.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <cmath>
#include <cstring>

namespace mrs::ros2::msgs {
namespace {

char* view(const std::string& s) { return const_cast<char*>(s.c_str()); }  // NOLINT: read only

geometry_msgs_msg_dds__Quaternion_ quaternion(const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.rotation());
  return {q.x(), q.y(), q.z(), q.w()};
}

}  // namespace

builtin_interfaces_msg_dds__Time_ to_time(double s) {
  double whole = std::floor(s);
  auto ns = static_cast<std::int64_t>(std::llround((s - whole) * 1e9));
  if (ns >= 1'000'000'000) {
    whole += 1;
    ns -= 1'000'000'000;
  }
  return {static_cast<std::int32_t>(whole), static_cast<std::uint32_t>(ns)};
}

std::int64_t to_ns(double s) {
  const auto t = to_time(s);
  return std::int64_t{t.sec} * 1'000'000'000 + t.nanosec;
}

std::vector<std::uint8_t> serialize(const void* sample, const dds_topic_descriptor_t& desc) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, 1);  // XCDR version 1
  dds_stream_writeLE(&os, static_cast<const char*>(sample), desc.m_ops);
  // Sized once and copied into: growing a 4-byte vector trips GCC 12's -Warray-bounds at -O3.
  std::vector<std::uint8_t> out(4 + os.x.m_index, 0);
  out[1] = 0x01;  // CDR_LE, options 0
  if (os.x.m_index > 0) std::memcpy(out.data() + 4, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

TfSample::TfSample(double stamp_s, std::vector<Frame> frames) : frames_(std::move(frames)) {
  const auto stamp = to_time(stamp_s);
  transforms_.resize(frames_.size());
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    auto& t = transforms_[i];
    const auto& f = frames_[i];
    t.header.stamp = stamp;
    t.header.frame_id = view(f.parent);
    t.child_frame_id = view(f.child);
    const Eigen::Vector3d p = f.pose.translation();
    t.transform.translation = {p.x(), p.y(), p.z()};
    t.transform.rotation = quaternion(f.pose);
  }
  const auto n = static_cast<std::uint32_t>(transforms_.size());
  msg_.transforms = {n, n, transforms_.data(), false};
}

JointStateSample::JointStateSample(double stamp_s, const std::vector<std::string>& names,
                                   const Eigen::VectorXd& q)
    : names_(names), position_(q.data(), q.data() + q.size()) {
  for (const auto& n : names_) name_ptrs_.push_back(view(n));
  msg_.header.stamp = to_time(stamp_s);
  msg_.header.frame_id = view(frame_);
  const auto k = static_cast<std::uint32_t>(name_ptrs_.size());
  msg_.name = {k, k, name_ptrs_.data(), false};
  const auto n = static_cast<std::uint32_t>(position_.size());
  msg_.position = {n, n, position_.data(), false};
  // velocity and effort: empty (the simulation's joints are positions)
}

StringSample::StringSample(std::string text) : text_(std::move(text)) { msg_.data = view(text_); }

rosgraph_msgs_msg_dds__Clock_ clock_sample(double time_s) { return {to_time(time_s)}; }

MarkerArraySample::MarkerArraySample(double stamp_s, std::vector<MarkerSpec> markers)
    : specs_(std::move(markers)) {
  const auto stamp = to_time(stamp_s);
  markers_.resize(specs_.size());
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const auto& s = specs_[i];
    auto& m = markers_[i];
    m.header.stamp = stamp;
    m.header.frame_id = view(s.frame);
    m.ns = view(s.ns);
    m.id = static_cast<std::int32_t>(i);
    m.type = s.type;
    m.action = s.action;
    const Eigen::Vector3d p = s.pose.translation();
    m.pose.position = {p.x(), p.y(), p.z()};
    m.pose.orientation = quaternion(s.pose);
    m.scale = {s.scale.x(), s.scale.y(), s.scale.z()};
    m.color = {s.rgba[0], s.rgba[1], s.rgba[2], s.rgba[3]};
    m.frame_locked = s.frame_locked;
    auto& pts = points_.emplace_back();
    for (const auto& q : s.points) pts.push_back({q.x(), q.y(), q.z()});
    const auto n = static_cast<std::uint32_t>(pts.size());
    m.points = {n, n, pts.data(), false};
    m.texture_resource = view(empty_);
    m.texture.header.frame_id = view(empty_);
    m.texture.format = view(empty_);
    m.text = view(empty_);
    m.mesh_resource = view(empty_);
    m.mesh_file.filename = view(empty_);
  }
  const auto n = static_cast<std::uint32_t>(markers_.size());
  msg_.markers = {n, n, markers_.data(), false};
}

void add_capsule(std::vector<MarkerSpec>& out, const std::string& frame, const std::string& ns,
                 const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                 const std::array<float, 4>& rgba) {
  const Eigen::Vector3d d = b - a;
  if (d.norm() > 1e-9) {
    // A CYLINDER's axis is its frame's z: turned onto a -> b, centred between them.
    MarkerSpec c{frame, ns, kCylinder};
    c.pose = Eigen::Translation3d((a + b) / 2) *
             Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d);
    c.scale = Eigen::Vector3d(2 * radius, 2 * radius, d.norm());
    c.rgba = rgba;
    out.push_back(std::move(c));
  }
  for (const auto& end : {a, b}) {
    MarkerSpec s{frame, ns, kSphere};
    s.pose = Eigen::Translation3d(end) * Eigen::Isometry3d::Identity();
    s.scale = Eigen::Vector3d::Constant(2 * radius);
    s.rgba = rgba;
    out.push_back(std::move(s));
  }
}

std::vector<Eigen::Isometry3d> segment_frames(const std::vector<sim::RobotModel::Segment>& chain,
                                              const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> out;
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  Eigen::Index j = 0;
  for (const auto& seg : chain) {
    f = f * seg.origin;
    using Joint = sim::RobotModel::Segment::Joint;
    if (seg.joint != Joint::kFixed) {
      const double v = j < q.size() ? q[j] : 0.0;
      ++j;
      if (seg.joint == Joint::kRevolute) {
        f = f * Eigen::AngleAxisd(v, seg.axis.normalized());
      } else {
        f = f * Eigen::Translation3d(v * seg.axis.normalized());
      }
    }
    out.push_back(f);
  }
  return out;
}

std::vector<Eigen::Vector3d> box_edges(const Eigen::Isometry3d& pose, const Eigen::Vector3d& center,
                                       const Eigen::Vector3d& size) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d sign((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    corners.push_back(pose * (center + sign.cwiseProduct(size)));
  }
  std::vector<Eigen::Vector3d> out;
  // Corners differing in one bit are joined by an edge.
  for (int i = 0; i < 8; ++i) {
    for (int bit : {1, 2, 4}) {
      if ((i & bit) == 0) {
        out.push_back(corners[static_cast<std::size_t>(i)]);
        out.push_back(corners[static_cast<std::size_t>(i | bit)]);
      }
    }
  }
  return out;
}

}  // namespace mrs::ros2::msgs
