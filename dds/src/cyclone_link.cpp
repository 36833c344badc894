#include "mrs/dds/cyclone_link.hpp"

#include <dds/dds.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "cyclone_util.hpp"
#include "mrs/msg/Primitive.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"

namespace mrs::dds {
namespace {

using namespace cyclone;  // NOLINT(google-build-using-namespace): this library's own helpers

// ---- the messages

struct CommandSample {
  explicit CommandSample(const sim::ToDriver& m, const std::vector<std::string>& names) {
    for (const auto& n : names) name_ptrs.push_back(view(n));
    msg.trajectory.joint_names = view(name_ptrs);
    if (const auto* s = std::get_if<sim::DriveStep>(&m)) {
      msg.id = s->id;
      msg.action = 0;
      msg.primitive = static_cast<std::uint8_t>(s->primitive.kind);
      object = s->primitive.object.str();
      other = s->primitive.other.str();
      composite = s->primitive.composite.str();
      msg.duration_s = s->primitive.duration_s;
      msg.time_s = s->start_s;
      from = values(s->from);
      if (s->goal.size() > 0) goal = values(s->goal);
    } else if (const auto* st = std::get_if<sim::DriveStop>(&m)) {
      msg.id = st->id;
      msg.action = 1;
      msg.time_s = st->at_s;
      from = values(st->joints);
    }
    msg.object = view(object);
    msg.other = view(other);
    msg.composite = view(composite);
    msg.trajectory.header.stamp = to_time(msg.time_s);
    msg.trajectory.header.frame_id = view(frame);
    points.resize(goal.empty() ? 1 : 2);
    points[0].positions = view(from);
    if (!goal.empty()) points[1].positions = view(goal);
    for (auto& p : points) {
      p.velocities = view(empty);
      p.accelerations = view(empty);
      p.effort = view(empty);
    }
    msg.trajectory.points = {static_cast<std::uint32_t>(points.size()),
                             static_cast<std::uint32_t>(points.size()), points.data(), false};
  }
  mrs_msg_dds__PrimitiveCommand_ msg{};
  std::string object, other, composite, frame;
  std::vector<char*> name_ptrs;
  std::vector<double> from, goal, empty;
  std::vector<trajectory_msgs_msg_dds__JointTrajectoryPoint_> points;
};

/// The command as the simulation sent it; none (logged) for a primitive kind this build does not
/// know (a session of another version).
std::optional<sim::ToDriver> command_of(const mrs_msg_dds__PrimitiveCommand_& c,
                                        const std::string& robot) {
  const auto& pts = c.trajectory.points;
  const Eigen::VectorXd at = pts._length > 0 ? joints(pts._buffer[0].positions) : Eigen::VectorXd();
  if (c.action == 1) return sim::DriveStop{c.id, robot, c.time_s, at};
  sim::DriveStep s;
  s.id = c.id;
  s.robot = robot;
  const auto kind = core::step_kind_at(c.primitive);
  if (!kind) {
    spdlog::error(
        "{}: command {} has primitive kind {}, which this driver does not know ({}): "
        "dropped; are the session and the driver of the same version?",
        robot, c.id, c.primitive, fmt::join(core::step_kind_names(), ", "));
    return std::nullopt;
  }
  s.primitive.kind = *kind;
  s.primitive.object = core::ObjectId{text(c.object)};
  s.primitive.other = core::ObjectId{text(c.other)};
  s.primitive.composite = core::ObjectId{text(c.composite)};
  s.primitive.duration_s = c.duration_s;
  s.start_s = c.time_s;
  s.from = at;
  if (pts._length > 1) s.goal = joints(pts._buffer[1].positions);
  return s;
}

/// The ROS 2 node name of `robot`'s driver: "<robot>_driver", with what a node name may not
/// hold (anything but letters, digits and '_') as '_'.
std::string driver_node_name(const std::string& robot) {
  std::string out = robot + "_driver";
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
  }
  if (std::isdigit(static_cast<unsigned char>(out.front()))) out.insert(out.begin(), '_');
  return out;
}

}  // namespace

// ---- the session's side

class CycloneSessionLink final : public SessionLink {
 public:
  CycloneSessionLink(const CycloneOptions& options,
                     std::map<std::string, std::vector<std::string>> joint_names)
      : options_(options), names_(std::move(joint_names)) {}
  ~CycloneSessionLink() override {
    {
      std::lock_guard lock(mu_);
      stopping_ = true;
    }
    stop_cv_.notify_all();
    if (watch_.joinable()) watch_.join();
    if (participant_ > 0) dds_delete(participant_);
  }
  CycloneSessionLink(const CycloneSessionLink&) = delete;
  CycloneSessionLink& operator=(const CycloneSessionLink&) = delete;

  core::Status open(const std::vector<std::string>& robots) {
    Maker m;
    participant_ = m.check(dds_create_participant(options_.domain, nullptr, nullptr),
                           fmt::format("a participant on domain {}", options_.domain));
    if (m.failed) return core::Failure{*m.failed};
    m.participant = participant_;
    Qos clock_qos;
    clock_qos.reliable().keep_last(1).transient_local();
    const auto clock_topic = m.topic_of(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", clock_qos);
    clock_ = m.check(dds_create_writer(participant_, clock_topic, clock_qos.q, nullptr),
                     "the clock's writer");
    for (const auto& robot : robots) {
      auto& r = robots_[robot];
      r.link = this;
      r.robot = robot;
      Qos command_qos;
      command_qos.reliable().keep_all();
      const auto command_topic = m.topic_of(&mrs_msg_dds__PrimitiveCommand__desc,
                                            topic("mrs", robot, "command"), command_qos);
      dds_listener_t* wl = dds_create_listener(&r);
      dds_lset_publication_matched(wl, &CycloneSessionLink::on_matched);
      r.command = m.check(dds_create_writer(participant_, command_topic, command_qos.q, wl),
                          robot + "'s command writer");
      dds_delete_listener(wl);
      Qos feedback_qos;
      feedback_qos.reliable().keep_all();
      const auto feedback_topic = m.topic_of(&mrs_msg_dds__PrimitiveFeedback__desc,
                                             topic("mrs", robot, "feedback"), feedback_qos);
      dds_listener_t* rl = dds_create_listener(&r);
      dds_lset_data_available(rl, &CycloneSessionLink::on_feedback);
      dds_lset_liveliness_changed(rl, &CycloneSessionLink::on_liveliness);
      dds_lset_subscription_matched(rl, &CycloneSessionLink::on_writer_matched);
      dds_lset_requested_incompatible_qos(rl, &CycloneSessionLink::on_incompatible);
      // The session's lease: a driver that offers a longer one does not match (and is named).
      Qos reader_qos;
      reader_qos.reliable().keep_all().lease(options_.lease);
      r.feedback = m.check(dds_create_reader(participant_, feedback_topic, reader_qos.q, rl),
                           robot + "'s feedback reader");
      dds_delete_listener(rl);
    }
    if (m.failed) return core::Failure{*m.failed};
    watch_ = std::thread([this] { watch(); });
    return core::ok();
  }

  void attach(const std::string& robot, Handlers handlers) override {
    auto it = robots_.find(robot);
    if (it == robots_.end()) return;
    std::lock_guard lock(mu_);
    it->second.handlers = std::move(handlers);
  }

  void send(const sim::ToDriver& message) override {
    if (const auto* c = std::get_if<sim::DriveClock>(&message)) {
      std::lock_guard lock(clock_mu_);
      if (c->until_s <= clock_s_) return;
      clock_s_ = c->until_s;
      rosgraph_msgs_msg_dds__Clock_ msg{to_time(c->until_s)};
      dds_write(clock_, &msg);
      return;
    }
    const std::string& robot = std::holds_alternative<sim::DriveStep>(message)
                                   ? std::get<sim::DriveStep>(message).robot
                                   : std::get<sim::DriveStop>(message).robot;
    auto it = robots_.find(robot);
    if (it == robots_.end()) return;
    static const std::vector<std::string> kNoNames;
    const auto n = names_.find(robot);
    CommandSample sample(message, n == names_.end() ? kNoNames : n->second);
    if (const auto rc = dds_write(it->second.command, &sample.msg); rc != DDS_RETCODE_OK) {
      // The driver's liveliness decides what becomes of its robot; a step not sent is waited
      // for until then.
      spdlog::error("DDS: a command to {}'s driver was not sent: {}", robot, dds_strretcode(rc));
    }
  }

  std::vector<std::string> wait_for(const std::vector<std::string>& robots,
                                    std::chrono::milliseconds timeout) override {
    std::unique_lock lock(mu_);
    auto missing = [&] {
      std::vector<std::string> out;
      for (const auto& r : robots) {
        auto it = robots_.find(r);
        if (it == robots_.end() || !it->second.present()) out.push_back(r);
      }
      return out;
    };
    // Polled as well as woken: a participant is looked up as it becomes known.
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!missing().empty() && std::chrono::steady_clock::now() < until)
      cv_.wait_for(lock, std::chrono::milliseconds(20));
    for (const auto& robot : missing()) {
      auto it = robots_.find(robot);
      if (it == robots_.end()) continue;
      const auto& r = it->second;
      const auto known = std::count_if(r.alive_writers.begin(), r.alive_writers.end(),
                                       [](const auto& w) { return w.second.has_value(); });
      spdlog::warn(
          "DDS: {}: {} live feedback writer(s) ({} of known participant), command readers of {} "
          "participant(s); a driver is there when one participant has both",
          robot, r.alive_writers.size(), known, r.readers.size());
    }
    return missing();
  }

 private:
  struct Robot {
    CycloneSessionLink* link = nullptr;
    std::string robot;
    dds_entity_t command = 0, feedback = 0;
    Handlers handlers;
    // A driver is there when one participant has both a live feedback writer and a command
    // reader the session's command writer has matched. Counting the two apart is not enough:
    // a killed driver's command reader stays matched until its participant's lease ends, so a
    // driver started again would count as there once its feedback writer is seen, before the
    // session has matched its command reader, and a step written in between would reach only
    // the dead reader (commands are volatile) and never be reported.
    // Live feedback writers and their participants (looked up once the reader lists the
    // writer as matched: a liveliness change may come before that).
    std::map<dds_instance_handle_t, std::optional<Guid>> alive_writers;
    std::set<Guid> readers;  // command readers' participants, as last looked up
    std::mutex telling;
    // Told to the handler last. The first appearance is told too (the proxy counts the driver
    // alive from the start, so it changes nothing); before it, discovery's steps are not news.
    bool reported_present = false;
    [[nodiscard]] bool present() {
      readers = matched_readers(command);
      for (auto& [handle, from] : alive_writers) {
        if (!from) {
          if (dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(feedback, handle)) {
            from = participant_key(*e);
            dds_builtintopic_free_endpoint(e);
          }
        }
        if (from && readers.count(*from) > 0) return true;
      }
      return false;
    }
  };
  static void on_matched(dds_entity_t /*writer*/, const dds_publication_matched_status_t /*st*/,
                         void* arg) {
    auto* r = static_cast<Robot*>(arg);
    r->link->changed(
        *r, [] {}, "its driver left");
  }
  /// Discovery's listeners may run before the match they tell of is listed (then the lookups
  /// in `present` miss it, and nothing would tell again): every robot is looked at again
  /// every 20 ms, and a change is told as from a listener.
  void watch() {
    std::unique_lock lock(mu_);
    while (!stopping_) {
      stop_cv_.wait_for(lock, std::chrono::milliseconds(20));
      if (stopping_) break;
      lock.unlock();
      for (auto& [name, r] : robots_)
        changed(
            r, [] {}, "its driver left");
      lock.lock();
    }
  }
  static void on_writer_matched(dds_entity_t /*reader*/,
                                const dds_subscription_matched_status_t /*st*/, void* arg) {
    // A live writer's participant can be looked up now.
    auto* r = static_cast<Robot*>(arg);
    r->link->changed(
        *r, [] {}, "its driver left");
  }
  static void on_incompatible(dds_entity_t /*reader*/,
                              const dds_requested_incompatible_qos_status_t /*st*/, void* arg) {
    auto* r = static_cast<Robot*>(arg);
    spdlog::error(
        "a driver of {} does not match the session: its liveliness lease must be at most the "
        "session's --lease-ms ({} ms)",
        r->robot, r->link->options_.lease.count());
  }
  static void on_liveliness(dds_entity_t /*reader*/, const dds_liveliness_changed_status_t st,
                            void* arg) {
    auto* r = static_cast<Robot*>(arg);
    // The writer whose liveliness changed: alive now, or lapsed or gone.
    r->link->changed(
        *r,
        [&] {
          if (st.alive_count_change > 0) {
            r->alive_writers.try_emplace(st.last_publication_handle);
          } else if (st.alive_count_change < 0) {
            r->alive_writers.erase(st.last_publication_handle);
          }
          if (st.alive_count == 0) r->alive_writers.clear();
        },
        fmt::format("its driver's liveliness lapsed (no sign of life for {} ms)",
                    r->link->options_.lease.count()));
  }
  template <typename F>
  void changed(Robot& r, F&& update, const std::string& why) {
    // One change told at a time, in the order decided: the match and liveliness listeners run
    // on different threads of Cyclone's.
    std::lock_guard order(r.telling);
    std::function<void(bool, std::string)> tell;
    bool present = false;
    {
      std::lock_guard lock(mu_);
      update();
      present = r.present();
      if (present != r.reported_present) {
        r.reported_present = present;
        tell = r.handlers.liveliness;  // none yet: the proxy has not started
      }
    }
    cv_.notify_all();
    if (tell) tell(present, present ? "" : fmt::format("{}: {}", r.robot, why));
  }
  static void on_feedback(dds_entity_t reader, void* arg) {
    auto* r = static_cast<Robot*>(arg);
    std::function<void(sim::DriveReport)> to;
    {
      std::lock_guard lock(r->link->mu_);
      to = r->handlers.report;
    }
    std::array<void*, kTakeBatch> samples{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    for (;;) {
      const int n = dds_take(reader, samples.data(), infos.data(), kTakeBatch, kTakeBatch);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (!infos[static_cast<std::size_t>(i)].valid_data || !to) continue;
        const auto& f = *static_cast<const mrs_msg_dds__PrimitiveFeedback_*>(
            samples[static_cast<std::size_t>(i)]);
        sim::DriveReport rep;
        rep.robot = r->robot;
        rep.id = f.id;
        rep.status = static_cast<sim::DriveReport::Status>(std::min<std::uint8_t>(f.status, 2));
        rep.stamp_s = f.time_s;
        rep.joints = joints(f.state.position);
        rep.reason = text(f.reason);
        to(std::move(rep));
      }
      dds_return_loan(reader, samples.data(), n);
      if (n < static_cast<int>(kTakeBatch)) return;
    }
  }

  CycloneOptions options_;
  std::map<std::string, std::vector<std::string>> names_;
  dds_entity_t participant_ = 0;
  dds_entity_t clock_ = 0;
  std::map<std::string, Robot> robots_;  // made in open(), never changed after
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::condition_variable stop_cv_;  // wakes `watch` to stop
  std::thread watch_;
  std::mutex clock_mu_;
  double clock_s_ = 0;
};

core::Result<std::shared_ptr<SessionLink>> make_session_link(
    const CycloneOptions& options, const std::vector<std::string>& robots,
    std::map<std::string, std::vector<std::string>> joint_names) {
  auto link = std::make_shared<CycloneSessionLink>(options, std::move(joint_names));
  if (auto st = link->open(robots); !st) return core::Failure{st.error()};
  return std::shared_ptr<SessionLink>(std::move(link));
}

// ---- a driver's side

struct CycloneDriverLink::Impl {
  CycloneOptions options;
  std::string robot;
  dds_entity_t participant = 0, commands = 0, clock = 0, feedback = 0, states = 0, description = 0;
  dds_entity_t waitset = 0;
  dds_entity_t feedback_topic = 0;  // the feedback writer's, kept for present()
  NodeAnnouncement node;
  Handlers handlers;
  std::vector<std::string> names;
  // A session is the participant its commands come from; the clock followed is that
  // participant's, so that a session after another starts on its own clock.
  std::optional<Guid> session;
  std::map<dds_instance_handle_t, Guid> participant_of_writer;
  std::map<Guid, double> clock_of;
  // Commands taken but not yet acted on: those of a session whose feedback reader this
  // driver's feedback writer has not discovered yet. Discovery runs each way on its own: the
  // session may see this driver (and send it steps) before this driver sees the session's
  // reader, and a report written then would reach nobody (volatile), leaving the session
  // waiting for it. The steps wait here instead, in order.
  std::deque<std::pair<std::optional<Guid>, sim::ToDriver>> held;
  std::set<Guid> reached;  // sessions whose feedback reader the writer has matched

  /// Whether the feedback writer has matched a reader of participant `p`.
  bool feedback_reaches(const Guid& p) {
    if (reached.count(p) != 0) return true;
    if (matched_readers(feedback).count(p) == 0) return false;
    reached.insert(p);
    return true;
  }

  std::optional<Guid> participant_of(dds_entity_t reader, dds_instance_handle_t writer) {
    if (auto it = participant_of_writer.find(writer); it != participant_of_writer.end())
      return it->second;
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer);
    if (e == nullptr) return std::nullopt;
    const Guid g = participant_key(*e);
    dds_builtintopic_free_endpoint(e);
    participant_of_writer[writer] = g;
    return g;
  }
};

core::Result<std::unique_ptr<CycloneDriverLink>> CycloneDriverLink::make(
    const CycloneOptions& options, const std::string& robot, bool present) {
  std::unique_ptr<CycloneDriverLink> link(new CycloneDriverLink);
  link->impl_ = std::make_unique<Impl>();
  auto& d = *link->impl_;
  d.options = options;
  d.robot = robot;
  Maker m;
  d.participant = m.check(ros2_participant(options.domain),
                          fmt::format("a participant on domain {}", options.domain));
  if (m.failed) return core::Failure{*m.failed};
  m.participant = d.participant;
  Qos command_qos;
  command_qos.reliable().keep_all();
  d.commands = m.check(dds_create_reader(d.participant,
                                         m.topic_of(&mrs_msg_dds__PrimitiveCommand__desc,
                                                    topic("mrs", robot, "command"), command_qos),
                                         command_qos.q, nullptr),
                       "the command reader");
  Qos clock_qos;
  clock_qos.reliable().keep_last(1).transient_local();
  d.clock = m.check(
      dds_create_reader(d.participant,
                        m.topic_of(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", clock_qos),
                        clock_qos.q, nullptr),
      "the clock reader");
  Qos feedback_qos;
  feedback_qos.reliable().keep_all().lease(options.lease);
  d.feedback_topic = m.topic_of(&mrs_msg_dds__PrimitiveFeedback__desc,
                                topic("mrs", robot, "feedback"), feedback_qos);
  if (present) {
    d.feedback =
        m.check(dds_create_writer(d.participant, d.feedback_topic, feedback_qos.q, nullptr),
                "the feedback writer");
  }
  Qos state_qos;
  state_qos.reliable().keep_last(10);
  d.states = m.check(dds_create_writer(d.participant,
                                       m.topic_of(&sensor_msgs_msg_dds__JointState__desc,
                                                  topic("rt", robot, "joint_states"), state_qos),
                                       state_qos.q, nullptr),
                     "the joint-state writer");
  Qos description_qos;  // as robot_state_publisher offers it
  description_qos.reliable().keep_last(1).transient_local();
  d.description = m.check(
      dds_create_writer(d.participant,
                        m.topic_of(&std_msgs_msg_dds__String__desc,
                                   topic("rt", robot, "robot_description"), description_qos),
                        description_qos.q, nullptr),
      "the robot_description writer");
  // Its ROS 2 topics (rt/...) as the node's; MRS's own command and feedback are not ROS topics.
  if (!m.failed) {
    d.node.open(m, driver_node_name(robot));
    d.node.readers = {d.clock};
    d.node.writers = {d.states, d.description};
    m.check(d.node.write(), "the node's announcement");
  }
  d.waitset = m.check(dds_create_waitset(d.participant), "a waitset");
  if (!m.failed) {
    for (auto rd : {d.commands, d.clock}) {
      const auto cond = dds_create_readcondition(rd, DDS_ANY_STATE);
      m.check(cond, "a read condition");
      if (cond > 0) m.check(dds_waitset_attach(d.waitset, cond, rd), "a waitset attachment");
    }
  }
  if (m.failed) return core::Failure{*m.failed};
  return link;
}

CycloneDriverLink::~CycloneDriverLink() {
  if (impl_ && impl_->participant > 0) dds_delete(impl_->participant);
}

void CycloneDriverLink::attach(Handlers handlers) { impl_->handlers = std::move(handlers); }

void CycloneDriverLink::present(bool there) {
  auto& d = *impl_;
  if (there == (d.feedback > 0)) return;
  if (!there) {
    dds_delete(d.feedback);
    d.feedback = 0;
    d.reached.clear();  // a writer made again is matched again
    return;
  }
  Qos qos;
  qos.reliable().keep_all().lease(d.options.lease);
  d.feedback = dds_create_writer(d.participant, d.feedback_topic, qos.q, nullptr);
  if (d.feedback < 0) {
    spdlog::error("{}: the feedback writer: {}", d.robot, dds_strretcode(d.feedback));
    d.feedback = 0;
  }
}

void CycloneDriverLink::report(const sim::DriveReport& report) {
  if (impl_->feedback <= 0) return;  // not there for the session
  StateSample state(report.stamp_s, impl_->names, report.joints);
  mrs_msg_dds__PrimitiveFeedback_ msg{};
  msg.id = report.id;
  msg.status = static_cast<std::uint8_t>(report.status);
  msg.time_s = report.stamp_s;
  msg.state = state.msg;
  msg.reason = view(report.reason);
  dds_write(impl_->feedback, &msg);
}

void CycloneDriverLink::joint_state(double stamp_s, const std::vector<std::string>& names,
                                    const Eigen::VectorXd& positions) {
  if (impl_->names.empty()) impl_->names = names;
  if (impl_->states <= 0) return;  // the robot's own controller publishes them
  StateSample state(stamp_s, names, positions);
  dds_write(impl_->states, &state.msg);
}

void CycloneDriverLink::describe(const std::string& urdf) {
  std_msgs_msg_dds__String_ msg{};
  msg.data = view(urdf);
  dds_write(impl_->description, &msg);
}

void CycloneDriverLink::publish_joint_states(bool on) {
  auto& d = *impl_;
  if (on || d.states <= 0) return;
  auto& w = d.node.writers;
  w.erase(std::remove(w.begin(), w.end(), d.states), w.end());
  dds_delete(d.states);
  d.states = 0;
  if (const auto rc = d.node.write(); rc < 0)
    spdlog::warn("{}: the node's announcement: {}", d.robot, dds_strretcode(rc));
}

std::int32_t CycloneDriverLink::participant() const { return impl_->participant; }

void CycloneDriverLink::add_to_node(const std::vector<std::int32_t>& readers,
                                    const std::vector<std::int32_t>& writers) {
  auto& d = *impl_;
  d.node.readers.insert(d.node.readers.end(), readers.begin(), readers.end());
  d.node.writers.insert(d.node.writers.end(), writers.begin(), writers.end());
  for (auto rd : readers) {
    const auto cond = dds_create_readcondition(rd, DDS_ANY_STATE);
    if (cond > 0) dds_waitset_attach(d.waitset, cond, rd);
  }
  if (const auto rc = d.node.write(); rc < 0)
    spdlog::warn("{}: the node's announcement: {}", d.robot, dds_strretcode(rc));
}

void CycloneDriverLink::spin(std::chrono::milliseconds timeout, bool alive) {
  auto& d = *impl_;
  if (alive) dds_assert_liveliness(d.participant);
  std::array<dds_attach_t, 4> ready{};
  // Held commands are looked at again soon: the match they wait for wakes nothing here.
  const auto wait = d.held.empty() ? timeout : std::min(timeout, std::chrono::milliseconds(5));
  if (dds_waitset_wait(d.waitset, ready.data(), ready.size(), DDS_MSECS(wait.count())) <= 0 &&
      d.held.empty())
    return;
  std::array<void*, kTakeBatch> samples{};
  std::array<dds_sample_info_t, kTakeBatch> infos{};
  for (;;) {
    const int n = dds_take(d.commands, samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const auto& info = infos[static_cast<std::size_t>(i)];
      if (!info.valid_data) continue;
      auto command = command_of(
          *static_cast<const mrs_msg_dds__PrimitiveCommand_*>(samples[static_cast<std::size_t>(i)]),
          d.robot);
      if (command)
        d.held.emplace_back(d.participant_of(d.commands, info.publication_handle),
                            std::move(*command));
    }
    dds_return_loan(d.commands, samples.data(), n);
    if (n < static_cast<int>(kTakeBatch)) break;
  }
  while (!d.held.empty()) {
    auto& [from, m] = d.held.front();
    if (from && !d.feedback_reaches(*from)) break;  // its reports would reach nobody yet
    if (from && from != d.session) {
      d.session = from;
      if (d.handlers.session) d.handlers.session();
      if (auto c = d.clock_of.find(*from); c != d.clock_of.end() && d.handlers.clock)
        d.handlers.clock(sim::DriveClock{c->second});
    }
    auto message = std::move(m);
    d.held.pop_front();
    if (auto* s = std::get_if<sim::DriveStep>(&message)) {
      if (d.handlers.step) d.handlers.step(std::move(*s));
    } else if (d.handlers.stop) {
      d.handlers.stop(std::get<sim::DriveStop>(message));
    }
  }
  double clock = -1;
  for (;;) {
    const int n = dds_take(d.clock, samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const auto& info = infos[static_cast<std::size_t>(i)];
      if (!info.valid_data) continue;
      const double t = from_time(
          static_cast<const rosgraph_msgs_msg_dds__Clock_*>(samples[static_cast<std::size_t>(i)])
              ->clock);
      const auto from = d.participant_of(d.clock, info.publication_handle);
      if (!from) continue;
      auto& latest = d.clock_of[*from];
      latest = std::max(latest, t);
      if (from == d.session) clock = std::max(clock, t);
    }
    dds_return_loan(d.clock, samples.data(), n);
    if (n < static_cast<int>(kTakeBatch)) break;
  }
  if (clock >= 0 && d.handlers.clock) d.handlers.clock(sim::DriveClock{clock});
}

bool CycloneDriverLink::session_seen() const {
  dds_subscription_matched_status_t st{};
  dds_get_subscription_matched_status(impl_->commands, &st);
  return st.current_count > 0;
}

}  // namespace mrs::dds
