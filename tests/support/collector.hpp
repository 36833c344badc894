#pragma once

// The one collecting actor of the tests: `Collector<Ms...>` takes messages of the types `Ms` and
// keeps them in its `Inbox`, by type, in arrival order. `collect<Ms...>(rt, name)` spawns one
// and hands back its address and its inbox.
//
// The inbox is written on the collector's strand. Read it once the runtime is idle (the
// deterministic runtime after `run_until_idle`, the thread pool after `wait_idle`), or count
// arrivals in `on_each`, which runs on the strand after each message is kept.

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "mrs/actors/actor.hpp"

namespace mrs::testing {

template <typename... Ms>
class Inbox {
 public:
  template <typename M>
  [[nodiscard]] std::vector<M>& of() {
    return std::get<std::vector<M>>(got_);
  }
  template <typename M>
  [[nodiscard]] const std::vector<M>& of() const {
    return std::get<std::vector<M>>(got_);
  }
  /// Messages of every type kept so far.
  [[nodiscard]] std::size_t size() const { return (std::get<std::vector<Ms>>(got_).size() + ...); }
  void clear() { (std::get<std::vector<Ms>>(got_).clear(), ...); }

  /// Runs on the collector's strand after each message is kept (may be empty).
  std::function<void(const Inbox&)> on_each;

 private:
  std::tuple<std::vector<Ms>...> got_;
};

template <typename... Ms>
class Collector : public actors::Actor<std::variant<Ms...>> {
  static_assert(((!actors::RequestMessage<Ms>)&&...),
                "a collector takes plain messages; a request needs an actor that answers it");

 public:
  explicit Collector(std::shared_ptr<Inbox<Ms...>> inbox) : inbox_(std::move(inbox)) {}

  template <typename M>
  void on(M m) {
    inbox_->template of<M>().push_back(std::move(m));
    if (inbox_->on_each) inbox_->on_each(*inbox_);
  }

 private:
  std::shared_ptr<Inbox<Ms...>> inbox_;
};

template <typename... Ms>
struct Collecting {
  actors::Address<std::variant<Ms...>> address;
  std::shared_ptr<Inbox<Ms...>> inbox;
};

/// Spawns a `Collector<Ms...>` named `name` on `rt` (any runtime), with `options` otherwise.
template <typename... Ms>
Collecting<Ms...> collect(actors::Runtime& rt, std::string name = "collector",
                          actors::SpawnOptions options = {}) {
  auto inbox = std::make_shared<Inbox<Ms...>>();
  options.name = std::move(name);
  auto address = rt.spawn<Collector<Ms...>>(std::move(options), inbox);
  return {std::move(address), std::move(inbox)};
}

/// Asks `to` the request `msg` from an actor of its own (named "asker") and keeps the answer:
/// for a test that needs a reply where no actor of its own asks. Returns the answer's holder,
/// filled when the reply is delivered (empty after an error or a timeout of `timeout`).
template <typename P, typename M>
std::shared_ptr<std::optional<typename M::Reply>> ask(actors::Runtime& rt,
                                                      const actors::Address<P>& to, M msg,
                                                      actors::Duration timeout) {
  using R = typename M::Reply;
  struct Nothing {};
  class Asker : public actors::Actor<std::variant<Nothing>> {
   public:
    Asker(actors::Address<P> t, M m, actors::Duration d, std::shared_ptr<std::optional<R>> o)
        : to_(std::move(t)), msg_(std::move(m)), timeout_(d), out_(std::move(o)) {}
    void on_start() override {
      this->request(to_, msg_, timeout_, [out = out_](actors::Reply<R> r) {
        if (r) *out = std::move(*r);
      });
    }
    void on(Nothing) {}

   private:
    actors::Address<P> to_;
    M msg_;
    actors::Duration timeout_;
    std::shared_ptr<std::optional<R>> out_;
  };
  auto out = std::make_shared<std::optional<R>>();
  (void)rt.spawn<Asker>({.name = "asker"}, to, std::move(msg), timeout, out);
  return out;
}

}  // namespace mrs::testing
