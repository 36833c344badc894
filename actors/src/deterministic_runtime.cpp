#include "mrs/actors/deterministic_runtime.hpp"

#include <algorithm>

#include "timer_queue.hpp"

namespace mrs::actors {
namespace {

bool type_matches(std::string_view pattern, std::string_view type) {
  if (pattern.empty() || pattern == type) return true;
  return type.size() > pattern.size() + 2 && type.ends_with(pattern) &&
         type.substr(type.size() - pattern.size() - 2, 2) == "::";
}

}  // namespace

DeterministicRuntime::DeterministicRuntime(std::uint64_t seed)
    : seed_(seed), rng_(seed), timers_(std::make_unique<detail::TimerQueue>()) {
  enable_tracing();  // every delivery feeds the digest
}

DeterministicRuntime::~DeterministicRuntime() { shutdown(false); }

void DeterministicRuntime::prepare_cell(CellBase& /*cell*/) {}

void DeterministicRuntime::schedule(CellBase& cell) { ready_.push_back(&cell); }
void DeterministicRuntime::resume(CellBase& cell) { cell.settle_idle(); }
void DeterministicRuntime::on_idle(CellBase& /*cell*/) {}

void DeterministicRuntime::record(const TraceEvent& event) {
  digest_.add(event);
  Runtime::record(event);
}

DeterministicRuntime::Fault* DeterministicRuntime::match_fault(ActorId from, ActorId to,
                                                               std::string_view type) {
  for (auto& f : faults_) {
    if (f.match.from && *f.match.from != from) continue;
    if (f.match.to && *f.match.to != to) continue;
    if (!type_matches(f.match.type, type)) continue;
    if (++f.seen == f.match.nth) return &f;
  }
  return nullptr;
}

bool DeterministicRuntime::step() {
  struct Candidate {
    CellBase* cell;
    bool system;
    ActorId sender;
  };
  std::vector<Candidate> candidates;
  std::vector<ActorId> senders;
  std::vector<CellBase*> still_ready;
  still_ready.reserve(ready_.size());
  for (CellBase* cell : ready_) {
    const std::size_t before = candidates.size();
    if (cell->has_system()) candidates.push_back({cell, true, ActorId{}});
    senders.clear();
    cell->user_senders(senders);
    for (const auto s : senders) candidates.push_back({cell, false, s});
    if (candidates.size() > before || cell->settle_idle()) still_ready.push_back(cell);
  }
  ready_.swap(still_ready);
  if (candidates.empty()) return false;

  const Candidate pick = candidates[rng_() % candidates.size()];
  ++steps_;
  if (pick.system) {
    pick.cell->deliver_one_system();
    pick.cell->notify_if_drained();
    return true;
  }
  auto env = pick.cell->extract_user_from(pick.sender);
  const ActorId to = pick.cell->id();
  if (Fault* fault = match_fault(pick.sender, to, env->type())) {
    ++faults_applied_;
    if (fault->kind == FaultKind::kDrop) {
      digest_.mix(std::string_view("fault:drop"));
      digest_.mix(env->type());
      return true;
    }
    digest_.mix(std::string_view("fault:delay"));
    digest_.mix(env->type());
    held_.emplace(std::make_pair(now_ + fault->delay, timers_->next_seq()),
                  Held{pick.cell->shared_from_this(), std::move(env)});
    return true;
  }
  const std::uint64_t n = ++delivered_to_[to];
  auto crash = crash_at_.find(to);
  const bool inject = crash != crash_at_.end() && crash->second == n;
  if (inject) ++faults_applied_;
  pick.cell->deliver_extracted(*env, inject);
  pick.cell->notify_if_drained();
  return true;
}

std::size_t DeterministicRuntime::run_until_idle(std::size_t max_steps) {
  std::size_t n = 0;
  while (n < max_steps && step()) ++n;
  return n;
}

void DeterministicRuntime::advance(Duration by) {
  const Duration target = now_ + by;
  run_until_idle();
  for (;;) {
    const auto next_timer = timers_->next_due();
    const bool has_timer = next_timer && *next_timer <= target;
    const bool has_held = !held_.empty() && held_.begin()->first.first <= target;
    if (!has_timer && !has_held) break;
    // Whichever is due first; at equal times, whichever was armed first.
    const bool timer_first = has_timer && (!has_held || timers_->next_key() < held_.begin()->first);
    if (timer_first) {
      now_ = *next_timer;
      const auto due = timers_->pop();
      due.cell->enqueue_system(detail::SystemEnvelope{ActorId{}, detail::SysTimer{due.timer_id}});
    } else {
      auto node = held_.extract(held_.begin());
      now_ = node.key().first;
      node.mapped().cell->requeue(std::move(node.mapped().env));
    }
    run_until_idle();
  }
  now_ = target;
}

detail::TimerToken DeterministicRuntime::arm_timer(CellBase& cell, std::uint64_t timer_id,
                                                   Duration after) {
  const auto key = timers_->arm(now_ + std::max(after, Duration{0}), &cell, timer_id);
  return detail::TimerToken{nullptr, key};
}

void DeterministicRuntime::disarm_timer(CellBase& /*cell*/, detail::TimerToken& token) {
  timers_->disarm(token.key);
}

void DeterministicRuntime::drop_message(MessageMatch match) {
  faults_.push_back(Fault{std::move(match), FaultKind::kDrop, Duration{0}});
}

void DeterministicRuntime::delay_message(MessageMatch match, Duration by) {
  faults_.push_back(Fault{std::move(match), FaultKind::kDelay, by});
}

void DeterministicRuntime::crash_actor(ActorId actor, std::uint64_t nth_message) {
  crash_at_[actor] = nth_message;
}

void DeterministicRuntime::shutdown(bool drain) {
  if (shut_down_) return;
  shut_down_ = true;
  stop_accepting();
  if (drain) run_until_idle();
  auto all = cells();
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    (*it)->enqueue_system(detail::SystemEnvelope{ActorId{}, detail::SysStop{"runtime shutdown"}});
    run_until_idle();
  }
  held_.clear();
  timers_->clear();
}

}  // namespace mrs::actors
