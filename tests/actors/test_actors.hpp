#pragma once

// Small actors shared by the actor-runtime tests.

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "mrs/actors/actor.hpp"

namespace mrs::actors::testing {

// ---- Counter: increments, answers its count, throws on request.
struct Increment {
  int by = 1;
};
struct GetCount {
  using Reply = int;
};
struct Explode {};
using CounterProtocol = std::variant<Increment, GetCount, Explode>;

class Counter : public Actor<CounterProtocol> {
 public:
  void on(Increment m) { count_ += m.by; }
  int on(GetCount) const { return count_; }
  void on(Explode) { throw std::runtime_error("boom"); }

 private:
  int count_ = 0;
};

// ---- Recorder: keeps what it got, in order, in a log the test owns.
struct Note {
  int from = 0;
  int value = 0;
};
using RecorderProtocol = std::variant<Note>;

class Recorder : public Actor<RecorderProtocol> {
 public:
  explicit Recorder(std::shared_ptr<std::vector<Note>> log) : log_(std::move(log)) {}
  void on(Note n) { log_->push_back(n); }

 private:
  std::shared_ptr<std::vector<Note>> log_;
};

// ---- Asker: sends one request on start and keeps the outcome in a slot the test owns.
struct AskOutcome {
  bool done = false;
  bool ok = false;
  int value = 0;
  ErrorCode error = ErrorCode::kTimeout;
  std::string message;
};
struct NoMessages {};
using AskerProtocol = std::variant<NoMessages>;

template <typename Q, typename M>
class Asker : public Actor<AskerProtocol> {
 public:
  Asker(Address<Q> target, M msg, Duration timeout, std::shared_ptr<AskOutcome> out)
      : target_(std::move(target)), msg_(std::move(msg)), timeout_(timeout), out_(std::move(out)) {}

  void on_start() override {
    request(target_, msg_, timeout_, [out = out_](Reply<typename M::Reply> r) {
      out->done = true;
      out->ok = r.has_value();
      if (r) {
        out->value = static_cast<int>(*r);
      } else {
        out->error = r.error().code;
        out->message = r.error().message;
      }
    });
  }
  void on(NoMessages) {}

 private:
  Address<Q> target_;
  M msg_;
  Duration timeout_;
  std::shared_ptr<AskOutcome> out_;
};

// ---- Lifecycle: records start/stop/down events under its tag.
struct Watch {
  ActorRef target;
};
using LifecycleProtocol = std::variant<Watch>;

class Lifecycle : public Actor<LifecycleProtocol> {
 public:
  Lifecycle(std::string tag, std::shared_ptr<std::vector<std::string>> log)
      : tag_(std::move(tag)), log_(std::move(log)) {}
  void on_start() override { log_->push_back(tag_ + ":start"); }
  void on_stop() override { log_->push_back(tag_ + ":stop"); }
  void on_down(ActorId who, const std::string& reason) override {
    log_->push_back(tag_ + ":down " + core::to_string(who) + " " + reason);
  }
  void on(Watch w) { monitor(w.target); }

 private:
  std::string tag_;
  std::shared_ptr<std::vector<std::string>> log_;
};

}  // namespace mrs::actors::testing
