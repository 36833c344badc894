#include "mrs/actors/actor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace mrs::actors {
namespace {

template <typename... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <typename... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

std::string_view system_type_name(const detail::SystemMessage& msg) {
  return std::visit(
      Overloaded{
          [](const detail::SysStart&) { return std::string_view("sys:start"); },
          [](const detail::SysReply&) { return std::string_view("sys:reply"); },
          [](const detail::SysTimer&) { return std::string_view("sys:timer"); },
          [](const detail::SysDown&) { return std::string_view("sys:down"); },
          [](const detail::SysMonitor&) { return std::string_view("sys:monitor"); },
          [](const detail::SysChildFailed&) { return std::string_view("sys:child_failed"); },
          [](const detail::SysRestart&) { return std::string_view("sys:restart"); },
          [](const detail::SysStop&) { return std::string_view("sys:stop"); },
      },
      msg);
}

/// The supervisor's decision for a failed child: its policy, except that a restart beyond the
/// allowed rate becomes an escalation. `history` holds the times of the child's past restarts.
FailurePolicy decide(const SupervisionOptions& options, std::vector<Duration>& history,
                     Duration now) {
  if (options.policy != FailurePolicy::kRestart) return options.policy;
  std::erase_if(history, [&](Duration t) { return now - t > options.window; });
  if (static_cast<int>(history.size()) >= options.max_restarts) return FailurePolicy::kEscalate;
  history.push_back(now);
  return FailurePolicy::kRestart;
}

}  // namespace

std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kTimeout:
      return "timeout";
    case ErrorCode::kActorStopped:
      return "actor stopped";
    case ErrorCode::kMailboxFull:
      return "mailbox full";
    case ErrorCode::kDropped:
      return "dropped";
    case ErrorCode::kHandlerFailed:
      return "handler failed";
  }
  return "unknown";
}

// ---- ActorRef

ActorId ActorRef::id() const noexcept { return cell_ ? cell_->id() : ActorId{}; }

void ActorRef::stop(std::string reason) const {
  if (!cell_) return;
  const ActorId from = detail::tl_current_cell ? detail::tl_current_cell->id() : ActorId{};
  cell_->enqueue_system(detail::SystemEnvelope{from, detail::SysStop{std::move(reason)}});
}

ActorMetrics ActorRef::metrics() const { return cell_ ? cell_->metrics() : ActorMetrics{}; }

// ---- CellBase: any thread

CellBase::CellBase(Runtime& rt, ActorId id, SpawnOptions options,
                   std::shared_ptr<CellBase> supervisor)
    : runtime_(&rt), id_(id), options_(std::move(options)), supervisor_(supervisor) {
  if (options_.name.empty()) options_.name = "actor-" + core::to_string(id_);
}

CellBase::~CellBase() = default;

bool CellBase::enqueue_system(detail::SystemEnvelope env) {
  bool must_schedule = false;
  {
    std::lock_guard lock(mu_);
    if (state_ == State::kStopped) return false;
    sys_.push_back(std::move(env));
    must_schedule = mark_scheduled_locked();
  }
  if (must_schedule) schedule();
  return true;
}

bool CellBase::stopped() const {
  std::lock_guard lock(mu_);
  return state_ == State::kStopped;
}

ActorMetrics CellBase::metrics() const {
  ActorMetrics m;
  m.id = id_;
  m.name = options_.name;
  {
    std::lock_guard lock(mu_);
    m.stopped = state_ == State::kStopped;
    m.mailbox_size = user_size_locked();
  }
  constexpr auto kRelaxed = std::memory_order_relaxed;
  m.handled = handled_.load(kRelaxed);
  m.system_handled = system_handled_.load(kRelaxed);
  m.mailbox_high_water = high_water_.load(kRelaxed);
  m.handler_time = detail::cycles_to_duration(handler_cycles_.load(kRelaxed));
  m.rejected_full = rejected_full_.load(kRelaxed);
  m.dropped_oldest = dropped_oldest_.load(kRelaxed);
  m.dropped_on_stop = dropped_on_stop_.load(kRelaxed);
  m.late_replies = late_replies_.load(kRelaxed);
  m.timeouts = timeouts_.load(kRelaxed);
  m.failures = failures_.load(kRelaxed);
  m.restarts = restarts_.load(kRelaxed);
  return m;
}

void CellBase::send_reply(const detail::ReplyTo& to, ActorId from,
                          std::unique_ptr<detail::Box> value, std::optional<ActorError> error) {
  if (!to.requester) return;
  // A requester that has stopped no longer wants the answer: enqueue_system discards it.
  to.requester->enqueue_system(detail::SystemEnvelope{
      from, detail::SysReply{to.request_id, std::move(value), std::move(error)}});
}

void CellBase::schedule() { runtime_->schedule(*this); }

void CellBase::note_enqueued_locked(std::size_t user_size) noexcept {
  if (user_size > high_water_.load(std::memory_order_relaxed)) {
    high_water_.store(user_size, std::memory_order_relaxed);
  }
}

void CellBase::trace(ActorId sender, std::string_view type, bool system, Duration start,
                     Duration duration) {
  runtime_->record(TraceEvent{start, duration, sender, id_, type, system});
}

// ---- CellBase: deterministic runtime access

bool CellBase::has_system() {
  std::lock_guard lock(mu_);
  return !sys_.empty();
}

void CellBase::deliver_one_system() {
  detail::SystemEnvelope env;
  {
    std::lock_guard lock(mu_);
    if (sys_.empty()) return;
    env = std::move(sys_.front());
    sys_.pop_front();
  }
  handle_system(env);
}

bool CellBase::settle_idle() {
  std::lock_guard lock(mu_);
  const bool deliverable = !sys_.empty() || (state_ == State::kRunning && user_size_locked() > 0);
  if (!deliverable) scheduled_ = false;
  return deliverable;
}

bool CellBase::notify_if_drained() {
  {
    std::lock_guard lock(mu_);
    if (state_ != State::kRunning || !sys_.empty() || user_size_locked() != 0) return false;
  }
  if (!instance_) return false;
  {
    detail::CurrentCellScope scope(this);
    call_hook("on_drained", [&] { instance_->on_drained(); });
  }
  finish_handler();
  std::lock_guard lock(mu_);
  return !sys_.empty() || (state_ == State::kRunning && user_size_locked() != 0);
}

// ---- CellBase: the cell's strand

void CellBase::handle_system(detail::SystemEnvelope& env) {
  const bool tracing = runtime_->tracing();
  const Duration start = tracing ? runtime_->now() : Duration{0};
  const std::string_view type = system_type_name(env.msg);
  bool suspended = false;
  {
    std::lock_guard lock(mu_);
    suspended = state_ == State::kSuspended;
  }
  {
    detail::CurrentCellScope scope(this);
    std::visit(Overloaded{
                   [&](detail::SysStart&) {
                     if (!suspended) do_start();
                   },
                   [&](detail::SysReply& r) {
                     auto it = pending_.find(r.request_id);
                     if (suspended || it == pending_.end()) {
                       late_replies_.fetch_add(1, std::memory_order_relaxed);
                       return;
                     }
                     auto on_reply = std::move(it->second.on_reply);
                     const auto timer_id = it->second.timer_id;
                     pending_.erase(it);
                     cancel_timer(timer_id);
                     call_hook("reply handler", [&] { on_reply(r); });
                   },
                   [&](detail::SysTimer& t) {
                     auto it = timers_.find(t.timer_id);
                     if (suspended || it == timers_.end())
                       return;  // cancelled, or for a retired instance
                     auto fn = std::move(it->second.fn);
                     timers_.erase(it);
                     call_hook("timer", [&] { fn(); });
                   },
                   [&](detail::SysDown& d) {
                     if (suspended || !instance_) return;
                     call_hook("on_down", [&] { instance_->on_down(d.who, d.reason); });
                   },
                   [&](detail::SysMonitor& m) {
                     if (m.watcher) watchers_.push_back(m.watcher);
                   },
                   [&](detail::SysChildFailed& c) { on_child_failed(c.child, c.what); },
                   [&](detail::SysRestart&) { do_restart(); },
                   [&](detail::SysStop& s) { do_stop(s.reason); },
               },
               env.msg);
  }
  system_handled_.store(system_handled_.load(std::memory_order_relaxed) + 1,
                        std::memory_order_relaxed);
  if (tracing) trace(env.sender, type, true, start, runtime_->now() - start);
  finish_handler();
}

void CellBase::finish_handler() {
  if (!stop_requested_) return;
  stop_requested_ = false;
  do_stop("stopped itself");
}

void CellBase::call_hook(const char* hook, detail::UniqueFunction<void()> fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    handle_failure(std::string(hook) + ": " + e.what());
  } catch (...) {
    handle_failure(std::string(hook) + ": unknown exception");
  }
}

void CellBase::handle_failure(const std::string& what) {
  failures_.fetch_add(1, std::memory_order_relaxed);
  {
    std::lock_guard lock(mu_);
    if (state_ != State::kRunning) {
      spdlog::debug("actor {} ({}) failed while not running: {}", id_.value(), name(), what);
      return;
    }
    state_ = State::kSuspended;
  }
  spdlog::warn("actor {} ({}) failed: {}", id_.value(), name(), what);
  auto supervisor = supervisor_.lock();
  if (!supervisor ||
      !supervisor->enqueue_system(detail::SystemEnvelope{id_, detail::SysChildFailed{id_, what}})) {
    runtime_->root_supervise(*this, what);
  }
}

namespace {

void apply_decision(FailurePolicy decision, CellBase& child, ActorId supervisor,
                    const std::string& what) {
  switch (decision) {
    case FailurePolicy::kRestart:
      child.enqueue_system(detail::SystemEnvelope{supervisor, detail::SysRestart{}});
      return;
    case FailurePolicy::kStop:
    case FailurePolicy::kEscalate:
      child.enqueue_system(detail::SystemEnvelope{
          supervisor, detail::SysStop{"stopped by its supervisor after a failure: " + what}});
      return;
  }
}

}  // namespace

void CellBase::on_child_failed(ActorId child_id, const std::string& what) {
  auto it = std::find_if(children_.begin(), children_.end(),
                         [&](const auto& c) { return c->id() == child_id; });
  if (it == children_.end()) return;
  CellBase& child = **it;
  if (instance_) call_hook("on_child_failed", [&] { instance_->on_child_failed(child_id, what); });
  const auto decision =
      decide(child.options().supervision, child_restarts_[child_id], runtime_->now());
  apply_decision(decision, child, id_, what);
  if (decision == FailurePolicy::kEscalate) {
    handle_failure("child " + child.name() + " escalated: " + what);
  }
}

void Runtime::root_supervise(CellBase& child, const std::string& what) {
  FailurePolicy decision;
  {
    std::lock_guard lock(registry_mu_);
    decision = decide(child.options().supervision, root_restarts_[child.id()], now());
  }
  apply_decision(decision, child, ActorId{}, what);
  if (decision == FailurePolicy::kEscalate) {
    escalations_.fetch_add(1);
    spdlog::error("actor {} ({}) failure escalated to the root; it was stopped: {}",
                  child.id().value(), child.name(), what);
  }
}

void CellBase::do_start() {
  instance_ = factory_();
  instance_->cell_ = this;
  {
    std::lock_guard lock(mu_);
    state_ = State::kRunning;
  }
  call_hook("on_start", [&] { instance_->on_start(); });
}

void CellBase::do_restart() {
  {
    std::lock_guard lock(mu_);
    if (state_ != State::kSuspended) return;
  }
  retire_instance();
  restarts_.fetch_add(1, std::memory_order_relaxed);
  do_start();
}

void CellBase::retire_instance() {
  if (instance_) {
    try {
      instance_->on_stop();
    } catch (const std::exception& e) {
      spdlog::warn("actor {} ({}) on_stop failed: {}", id_.value(), name(), e.what());
    } catch (...) {
      spdlog::warn("actor {} ({}) on_stop failed", id_.value(), name());
    }
  }
  for (auto& [timer_id, timer] : timers_) runtime_->disarm_timer(*this, timer.token);
  timers_.clear();
  // Requests of the retired instance: their replies will be discarded as late.
  pending_.clear();
  instance_.reset();
}

void CellBase::do_stop(const std::string& reason) {
  std::deque<detail::SystemEnvelope> leftover;
  std::vector<detail::ReplyTo> requests;
  {
    std::lock_guard lock(mu_);
    if (state_ == State::kStopped) return;
    state_ = State::kStopped;
    leftover.swap(sys_);
    dropped_on_stop_.fetch_add(take_all_user_locked(requests), std::memory_order_relaxed);
  }
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    (*it)->enqueue_system(detail::SystemEnvelope{id_, detail::SysStop{"its supervisor stopped"}});
  }
  retire_instance();
  // The factory holds copies of the spawn arguments, which may hold addresses of other actors
  // (this one included): a stopped actor never restarts, so let them go and break such cycles.
  factory_ = Factory{};
  for (const auto& r : requests) {
    send_reply(r, id_, nullptr,
               ActorError{ErrorCode::kActorStopped, name() + " stopped before handling it"});
  }
  for (auto& env : leftover) {
    if (auto* m = std::get_if<detail::SysMonitor>(&env.msg); m && m->watcher) {
      watchers_.push_back(m->watcher);
    }
  }
  for (const auto& w : watchers_) {
    if (auto watcher = w.lock()) {
      watcher->enqueue_system(detail::SystemEnvelope{id_, detail::SysDown{id_, reason}});
    }
  }
  watchers_.clear();
  children_.clear();
  spdlog::debug("actor {} ({}) stopped: {}", id_.value(), name(), reason);
  runtime_->on_cell_stopped(*this);
}

void CellBase::register_request(std::uint64_t id, Duration timeout,
                                detail::UniqueFunction<void(detail::SysReply&)> on_reply) {
  const auto timer_id = start_timer(timeout, [this, id] {
    auto it = pending_.find(id);
    if (it == pending_.end()) return;
    auto cb = std::move(it->second.on_reply);
    pending_.erase(it);
    timeouts_.fetch_add(1, std::memory_order_relaxed);
    detail::SysReply r{id, nullptr, ActorError{ErrorCode::kTimeout, "no reply within the timeout"}};
    cb(r);
  });
  pending_.emplace(id, PendingRequest{std::move(on_reply), timer_id});
}

std::uint64_t CellBase::start_timer(Duration after, detail::UniqueFunction<void()> fn) {
  const auto timer_id = ++timer_seq_;
  auto token = runtime_->arm_timer(*this, timer_id, after);
  timers_.emplace(timer_id, Timer{std::move(fn), std::move(token)});
  return timer_id;
}

void CellBase::cancel_timer(std::uint64_t timer_id) {
  auto it = timers_.find(timer_id);
  if (it == timers_.end()) return;
  runtime_->disarm_timer(*this, it->second.token);
  timers_.erase(it);
}

void CellBase::monitor(const std::shared_ptr<CellBase>& target) {
  if (!target) return;
  if (!target->enqueue_system(
          detail::SystemEnvelope{id_, detail::SysMonitor{shared_from_this()}})) {
    enqueue_system(
        detail::SystemEnvelope{target->id(), detail::SysDown{target->id(), "already stopped"}});
  }
}

void CellBase::adopt_child(std::shared_ptr<CellBase> child) {
  children_.push_back(std::move(child));
}

// ---- Runtime

Runtime::Runtime() { detail::start_cycle_calibration(); }
Runtime::~Runtime() = default;

void Runtime::record(const TraceEvent& event) {
  if (trace_hook_) trace_hook_(event);
}

std::vector<ActorMetrics> Runtime::metrics() const {
  std::vector<ActorMetrics> out;
  for (const auto& c : cells()) out.push_back(c->metrics());
  return out;
}

std::vector<std::shared_ptr<CellBase>> Runtime::cells() const {
  std::lock_guard lock(registry_mu_);
  return cells_;
}

void Runtime::register_cell(std::shared_ptr<CellBase> cell) {
  std::lock_guard lock(registry_mu_);
  cells_.push_back(std::move(cell));
}

void Runtime::on_cell_stopped(CellBase& /*cell*/) {}

}  // namespace mrs::actors
