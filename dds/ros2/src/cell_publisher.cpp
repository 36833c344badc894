#include "mrs/ros2/cell_publisher.hpp"

#include <dds/dds.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <variant>

#include "cell_messages.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/ros2/bag.hpp"
#include "mrs/session/protocol.hpp"

namespace mrs::ros2 {
namespace {

/// The fixed frame: the cell's own (poses in the scenario are in it).
constexpr const char* kWorld = "world";
/// Wall time without a snapshot after which the last state is published: a viewer sees where
/// things stand while the simulation's clock stands (planning, waiting for the operator).
constexpr auto kIdle = std::chrono::milliseconds(200);
/// Over DDS only, the last frame again this often while nothing changes, for viewers that
/// start late (tf and joint states are volatile, as ROS 2 publishes them).
constexpr auto kRepublish = std::chrono::seconds(1);
/// Items waiting for the publisher's thread before a new snapshot replaces the last waiting.
constexpr std::size_t kMaxWaiting = 1024;

std::string topic_of(const std::string& robot, const char* name) {
  return "/" + robot + "/" + name;
}

/// A robot's base frame: its URDF's base link, under the robot's name, as robot_state_publisher
/// names the links with `frame_prefix: <robot>/`.
std::string base_frame(const std::string& robot) { return robot + "/base_link"; }

std::array<float, 4> colour_of(const std::string& kind) {
  if (kind == "obstacle") return {0.80F, 0.25F, 0.20F, 1.0F};
  if (kind == "pallet") return {0.55F, 0.40F, 0.25F, 1.0F};
  if (kind == core::kCompositeKind) return {0.45F, 0.55F, 0.70F, 1.0F};
  return {0.62F, 0.65F, 0.70F, 1.0F};  // a part
}

}  // namespace

/// What the markers show of one object; the markers are published again when any changes.
/// Outside the anonymous namespace: CellPublisher::Impl keeps the last ones, and a unity build
/// (which includes this file in another) would otherwise give Impl a member of internal type.
struct MarkerKey {
  std::string id;
  Eigen::Matrix4d wireframe;
  Eigen::Vector3d center, size;
  friend bool operator==(const MarkerKey& a, const MarkerKey& b) {
    return a.id == b.id && a.wireframe == b.wireframe && a.center == b.center && a.size == b.size;
  }
};

namespace {

bool same_state(const sim::WorldSnapshot& a, const sim::WorldSnapshot& b) {
  if (a.objects().size() != b.objects().size() || a.robots().size() != b.robots().size())
    return false;
  for (auto i = a.objects().begin(), j = b.objects().begin(); i != a.objects().end(); ++i, ++j) {
    if (i->first != j->first || !(i->second.solid.matrix() == j->second.solid.matrix()))
      return false;
  }
  for (auto i = a.robots().begin(), j = b.robots().begin(); i != a.robots().end(); ++i, ++j) {
    if (i->first != j->first || i->second.q != j->second.q) return false;
  }
  return true;
}

/// A participant as ROS 2's middleware makes one (user data "enclave=/;").
dds_entity_t ros2_participant(std::uint32_t domain) {
  dds_qos_t* qos = dds_create_qos();
  static constexpr char kEnclave[] = "enclave=/;";
  dds_qset_userdata(qos, kEnclave, sizeof kEnclave - 1);
  const auto p = dds_create_participant(domain, qos, nullptr);
  dds_delete_qos(qos);
  return p;
}

}  // namespace

struct CellPublisher::Impl {
  struct Topic {
    CellTopic info;
    const dds_topic_descriptor_t* desc = nullptr;
    dds_entity_t writer = 0;
    int bag_id = 0;
  };
  struct OperatorText {
    std::string text;
  };
  using Item = std::variant<std::shared_ptr<const sim::WorldSnapshot>, OperatorText>;

  const config::Scenario& scenario;  // outlives the publisher (the command line's)
  CellOptions o;
  std::shared_ptr<sim::PublishedWorld> world;
  std::unique_ptr<BagWriter> bag;
  dds_entity_t participant = 0;
  std::vector<Topic> topics;
  std::size_t clock = 0, tf = 0, tf_static = 0, markers = 0, arms = 0, operator_topic = 0,
              scene = 0, state = 0;
  struct Robot {
    std::vector<std::string> joints;
    std::size_t joint_states = 0, description = 0;
    // The chain and the capsules, taken once before the simulation runs: orocos-kdl's joints
    // cache their last pose in mutable members, so a RobotModel's kinematics must not be
    // called here while the simulation calls them (a data race that moved the simulation's
    // arms). The arms are posed from these with Eigen alone.
    std::vector<sim::RobotModel::Segment> segments;
    std::vector<sim::Workcell::ArmCapsule> capsules;
  };
  std::map<std::string, Robot> robots;

  std::mutex mu;
  std::condition_variable cv;
  std::deque<Item> queue;
  bool stopping = false;
  bool finished = false;
  std::uint64_t skipped = 0;  // snapshots replaced by newer ones while the worker was behind
  std::thread worker;

  // The worker's own.
  std::shared_ptr<const sim::WorldSnapshot> last_frame, pending;
  double latest_t = 0;
  std::string scene_text;  // the scene at the start, made before the simulation runs
  bool scene_sent = false;
  std::vector<MarkerKey> last_markers;
  std::chrono::steady_clock::time_point last_dds = std::chrono::steady_clock::now();

  Impl(const config::Scenario& s, CellOptions options) : scenario(s), o(std::move(options)) {}

  std::size_t add(CellTopic info, const dds_topic_descriptor_t* desc) {
    topics.push_back(Topic{std::move(info), desc, 0, 0});
    return topics.size() - 1;
  }
  void declare_topics();
  [[nodiscard]] core::Status open();
  void emit(std::size_t topic, const void* sample, double t_s, bool dds_only = false) {
    auto& t = topics[topic];
    if (t.writer > 0) dds_write(t.writer, sample);
    if (!dds_only && bag && t.bag_id > 0)
      bag->write(t.bag_id, msgs::to_ns(t_s), msgs::serialize(sample, *t.desc));
  }
  void publish_static();
  void run();
  void take(const std::shared_ptr<const sim::WorldSnapshot>& s);
  void frame(const sim::WorldSnapshot& s, bool dds_only = false);
  void publish_markers(const sim::WorldSnapshot& s);
  void make_scene();
  void publish_scene(const sim::WorldSnapshot& s);
  void publish_arms(const sim::WorldSnapshot& s, bool dds_only);
};

void CellPublisher::Impl::declare_topics() {
  const bool local_clock = o.remote_robots.empty();
  clock = add({"/clock", "rosgraph_msgs/msg/Clock", true, true, 1, local_clock, true},
              &rosgraph_msgs_msg_dds__Clock__desc);
  // As tf2's broadcasters offer them: static, reliable and transient local, the last kept;
  // dynamic, reliable, volatile, the last 100.
  tf_static = add({"/tf_static", "tf2_msgs/msg/TFMessage", true, true, 1},
                  &tf2_msgs_msg_dds__TFMessage__desc);
  tf = add({"/tf", "tf2_msgs/msg/TFMessage", true, false, 100}, &tf2_msgs_msg_dds__TFMessage__desc);
  markers = add({"/mrs/markers", "visualization_msgs/msg/MarkerArray", true, true, 1},
                &visualization_msgs_msg_dds__MarkerArray__desc);
  arms = add({"/mrs/arms", "visualization_msgs/msg/MarkerArray", true, false, 1},
             &visualization_msgs_msg_dds__MarkerArray__desc);
  for (const auto& r : scenario.model.robots) {
    const auto m = scenario.robot_models.find(r.id);
    if (m == scenario.robot_models.end() || !m->second) continue;
    auto& robot = robots[r.id];
    robot.joints = dds::joint_names(*m->second, dds::joint_prefix(o.joint_prefix, r.id));
    robot.segments = m->second->segments();
    robot.capsules = sim::Workcell::arm_capsules(*m->second);
    const bool local = o.remote_robots.count(r.id) == 0;
    robot.joint_states = add({topic_of(r.id, "joint_states"), "sensor_msgs/msg/JointState", true,
                              false, 10, local, true},
                             &sensor_msgs_msg_dds__JointState__desc);
    robot.description = add(
        {topic_of(r.id, "robot_description"), "std_msgs/msg/String", true, true, 1, local, true},
        &std_msgs_msg_dds__String__desc);
  }
  operator_topic = add({"/mrs/operator", "std_msgs/msg/String", true, false, 1000},
                       &std_msgs_msg_dds__String__desc);
  // What the page needs to show the session again (mrs replay): in the bag only.
  scene = add({"/mrs/scene", "std_msgs/msg/String", true, true, 1, false, true},
              &std_msgs_msg_dds__String__desc);
  state = add({"/mrs/state", "std_msgs/msg/String", true, false, 10, false, true},
              &std_msgs_msg_dds__String__desc);
}

core::Status CellPublisher::Impl::open() {
  auto fail = [](std::string m) { return core::Failure{core::Error{std::move(m)}}; };
  if (o.dds) {
    participant = ros2_participant(o.domain);
    if (participant < 0)
      return fail(fmt::format("DDS: a participant on domain {}: {}", o.domain,
                              dds_strretcode(participant)));
    for (auto& t : topics) {
      if (!t.info.dds) continue;
      dds_qos_t* qos = dds_create_qos();
      dds_qset_reliability(qos,
                           t.info.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                           DDS_SECS(1));
      dds_qset_durability(
          qos, t.info.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, t.info.depth);
      const std::string name = "rt" + t.info.name;
      const auto topic = dds_create_topic(participant, t.desc, name.c_str(), qos, nullptr);
      t.writer = topic < 0 ? topic : dds_create_writer(participant, topic, qos, nullptr);
      dds_delete_qos(qos);
      if (t.writer < 0)
        return fail(fmt::format("DDS: the writer of {}: {}", name, dds_strretcode(t.writer)));
    }
  }
  if (!o.record_dir.empty()) {
    auto b = BagWriter::create(o.record_dir);
    if (!b) return fail(b.error().message);
    bag = std::move(*b);
    for (auto& t : topics) {
      if (t.info.bag)
        t.bag_id =
            bag->add_topic({t.info.name, t.info.type, {t.info.reliable, t.info.transient_local}});
    }
  }
  return core::ok();
}

void CellPublisher::Impl::publish_static() {
  std::vector<msgs::Frame> frames;
  for (const auto& r : scenario.model.robots) frames.push_back({kWorld, base_frame(r.id), r.base});
  for (const auto& l : scenario.model.locations) frames.push_back({kWorld, l.name, l.center});
  const msgs::TfSample statics(0, std::move(frames));
  emit(tf_static, &statics.msg(), 0);
  for (const auto& [id, r] : robots) {
    const auto& model = *scenario.robot_models.at(id);
    const msgs::StringSample urdf(
        sim::urdf_with_joint_prefix(model.urdf_xml(), dds::joint_prefix(o.joint_prefix, id)));
    emit(r.description, &urdf.msg(), 0);
  }
}

void CellPublisher::Impl::make_scene() {
  // As the scenario sets the cell up (the simulation's first snapshot: the state frames that
  // follow have it as it is). Made here, before the simulation runs: scene_message reads the
  // robots' kinematics (see Robot).
  sim::ReadCell::Reply now;
  for (const auto& obj : scenario.model.objects)
    now.objects.push_back({obj.id, obj.pose.translation(), obj.wireframe.translation()});
  for (const auto& r : scenario.model.robots) {
    if (!r.available) now.unavailable.insert(r.id);
  }
  scene_text = session::scene_message(scenario, now, 0, "scene")
                   .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void CellPublisher::Impl::publish_scene(const sim::WorldSnapshot& s) {
  const msgs::StringSample text(scene_text);
  emit(scene, &text.msg(), s.time_s());
}

void CellPublisher::Impl::publish_markers(const sim::WorldSnapshot& s) {
  std::vector<MarkerKey> keys;
  for (const auto& [id, obj] : s.objects())
    keys.push_back({id, obj.wireframe.matrix(), obj.box.center, obj.box.size_m});
  if (keys == last_markers) return;
  last_markers = keys;
  std::vector<msgs::MarkerSpec> m;
  // First clear what was drawn: a welded part's markers go with it.
  m.push_back({kWorld, "", msgs::kCube, msgs::kDeleteAll});
  for (const auto& [id, obj] : s.objects()) {
    msgs::MarkerSpec solid{id, "solids"};
    solid.pose = Eigen::Translation3d(obj.box.center) * Eigen::Isometry3d::Identity();
    solid.scale = obj.box.size_m;
    solid.rgba = colour_of(obj.kind);
    solid.frame_locked = true;  // it moves with its frame on /tf
    m.push_back(std::move(solid));
    msgs::MarkerSpec wire{kWorld, "wireframes", msgs::kLineList};
    wire.scale = Eigen::Vector3d(0.004, 0, 0);  // a LINE_LIST's scale.x: the lines' width
    wire.rgba = {0.20F, 0.85F, 0.30F, 1.0F};
    wire.points = msgs::box_edges(obj.wireframe, obj.box.center, obj.box.size_m);
    m.push_back(std::move(wire));
  }
  for (const auto& l : scenario.model.locations) {
    msgs::MarkerSpec box{kWorld, "locations", msgs::kLineList};
    box.scale = Eigen::Vector3d(0.002, 0, 0);
    box.rgba = {0.30F, 0.55F, 0.95F, 0.8F};
    box.points = msgs::box_edges(l.center, Eigen::Vector3d::Zero(), l.size_m);
    m.push_back(std::move(box));
  }
  const msgs::MarkerArraySample sample(s.time_s(), std::move(m));
  emit(markers, &sample.msg(), s.time_s());
}

void CellPublisher::Impl::publish_arms(const sim::WorldSnapshot& s, bool dds_only) {
  // The arms as the simulation collides them (sim::Workcell::arm_capsules), from the joints
  // of the frame: a viewer sees them without robot_state_publisher (the shipped URDFs have no
  // visuals). The same markers, by the same ids, every frame.
  static constexpr std::array<std::array<float, 4>, 3> kColours{
      {{0.85F, 0.50F, 0.15F, 1.0F}, {0.25F, 0.50F, 0.85F, 1.0F}, {0.55F, 0.30F, 0.75F, 1.0F}}};
  std::vector<msgs::MarkerSpec> m;
  std::size_t k = 0;
  for (const auto& [id, r] : s.robots()) {
    const auto& colour = kColours[k++ % kColours.size()];
    const auto robot = robots.find(id);
    if (robot == robots.end()) continue;
    const auto frames = msgs::segment_frames(robot->second.segments, r.q);
    for (const auto& c : robot->second.capsules) {
      if (c.segment >= frames.size()) continue;
      const Eigen::Vector3d from =
          (c.segment == 0 ? r.base : r.base * frames[c.segment - 1]).translation();
      const Eigen::Vector3d to = (r.base * frames[c.segment]).translation();
      msgs::add_capsule(m, kWorld, id, from, to, c.radius_m, colour);
    }
  }
  const msgs::MarkerArraySample sample(s.time_s(), std::move(m));
  emit(arms, &sample.msg(), s.time_s(), dds_only);
}

void CellPublisher::Impl::frame(const sim::WorldSnapshot& s, bool dds_only) {
  const double t = s.time_s();
  const auto clock_sample = msgs::clock_sample(t);
  emit(clock, &clock_sample, t, dds_only);
  std::vector<msgs::Frame> solids;
  for (const auto& [id, obj] : s.objects()) solids.push_back({kWorld, id, obj.solid});
  const msgs::TfSample tf_sample(t, std::move(solids));
  emit(tf, &tf_sample.msg(), t, dds_only);
  for (const auto& [id, r] : s.robots()) {
    const auto robot = robots.find(id);
    if (robot == robots.end()) continue;
    const msgs::JointStateSample js(t, robot->second.joints, r.q);
    emit(robot->second.joint_states, &js.msg(), t, dds_only);
  }
  publish_arms(s, dds_only);
  if (!dds_only && bag) {
    const msgs::StringSample text(
        session::state_frame(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    emit(state, &text.msg(), t);
  }
  last_dds = std::chrono::steady_clock::now();
}

void CellPublisher::Impl::take(const std::shared_ptr<const sim::WorldSnapshot>& s) {
  if (s == last_frame || s == pending) return;
  const double t = s->time_s();
  latest_t = std::max(latest_t, t);
  if (!scene_sent) {
    publish_scene(*s);
    scene_sent = true;
  }
  publish_markers(*s);
  const double period = 1.0 / std::max(1.0, o.frame_hz);
  const bool due = !last_frame || t >= last_frame->time_s() + period - 1e-9;
  // The clock stands (this snapshot is at the instant of the last one): the state there.
  const bool standing = (last_frame && t == last_frame->time_s() && !same_state(*s, *last_frame)) ||
                        (pending && t == pending->time_s());
  if (due || standing) {
    frame(*s);
    last_frame = s;
    pending = nullptr;
  } else {
    pending = s;
  }
}

void CellPublisher::Impl::run() {
  publish_static();
  std::unique_lock lock(mu);
  for (;;) {
    if (queue.empty() && !stopping) cv.wait_for(lock, kIdle);
    if (queue.empty()) {
      lock.unlock();
      if (pending) {  // nothing came for a while: the state where the clock stands
        frame(*pending);
        last_frame = pending;
        pending = nullptr;
      } else if (last_frame && participant > 0 &&
                 std::chrono::steady_clock::now() - last_dds >= kRepublish) {
        frame(*last_frame, true);
      }
      lock.lock();
      if (stopping && queue.empty()) return;
      continue;
    }
    auto item = std::move(queue.front());
    queue.pop_front();
    lock.unlock();
    if (auto* s = std::get_if<std::shared_ptr<const sim::WorldSnapshot>>(&item)) {
      take(*s);
    } else {
      const msgs::StringSample text(std::move(std::get<OperatorText>(item).text));
      emit(operator_topic, &text.msg(), latest_t);
    }
    lock.lock();
  }
}

CellPublisher::CellPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

CellPublisher::~CellPublisher() {
  if (!impl_->finished) (void)finish();
  if (impl_->participant > 0) dds_delete(impl_->participant);
}

core::Result<std::unique_ptr<CellPublisher>> CellPublisher::start(
    const config::Scenario& scenario, CellOptions options,
    std::shared_ptr<sim::PublishedWorld> world) {
  auto impl = std::make_unique<Impl>(scenario, std::move(options));
  impl->world = std::move(world);
  impl->declare_topics();
  impl->make_scene();
  if (auto st = impl->open(); !st) {
    if (impl->participant > 0) dds_delete(impl->participant);
    return core::Failure{st.error()};
  }
  auto* i = impl.get();
  i->world->observe(
      [i](const std::shared_ptr<const sim::WorldSnapshot>& s) {
        {
          std::lock_guard lock(i->mu);
          // Behind (a large cell, a slow disk): the newest snapshot takes the place of the
          // last one waiting, so that the simulation never waits and memory stays bounded.
          auto* back =
              i->queue.empty()
                  ? nullptr
                  : std::get_if<std::shared_ptr<const sim::WorldSnapshot>>(&i->queue.back());
          if (back && i->queue.size() >= kMaxWaiting) {
            *back = s;
            ++i->skipped;
          } else {
            i->queue.emplace_back(s);
          }
        }
        i->cv.notify_one();
      },
      1.0 / std::max(1.0, i->o.frame_hz));
  i->worker = std::thread([i] { i->run(); });
  return std::unique_ptr<CellPublisher>(new CellPublisher(std::move(impl)));
}

void CellPublisher::operator_message(const nlohmann::json& message) {
  auto text = message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  {
    std::lock_guard lock(impl_->mu);
    if (impl_->stopping) return;
    impl_->queue.emplace_back(Impl::OperatorText{std::move(text)});
  }
  impl_->cv.notify_one();
}

core::Status CellPublisher::finish() {
  auto& d = *impl_;
  if (d.finished) return core::ok();
  d.finished = true;
  if (d.world) {
    // The session has ended: the world publishes no more, so the observer may go. Its latest
    // snapshot is taken as the last frame, whatever the rate.
    d.world->observe({});
    if (auto last = d.world->current()) {
      std::lock_guard lock(d.mu);
      d.queue.emplace_back(last);
    }
  }
  {
    std::lock_guard lock(d.mu);
    d.stopping = true;
  }
  d.cv.notify_all();
  if (d.worker.joinable()) d.worker.join();
  if (d.pending) d.frame(*d.pending);
  if (d.skipped > 0) {
    spdlog::warn(
        "ros2: {} snapshot(s) were not published: the publisher fell behind the simulation",
        d.skipped);
  }
  if (d.bag) return d.bag->close();
  return core::ok();
}

std::vector<CellTopic> CellPublisher::topics() const {
  std::vector<CellTopic> out;
  for (const auto& t : impl_->topics) out.push_back(t.info);
  return out;
}

}  // namespace mrs::ros2
