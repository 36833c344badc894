// bench_actors: message throughput of the MRS actor runtime against raw Asio strands and CAF 0.17,
// all measured in the same run on the same machine.
//
// Cases (each run --reps times, the median reported):
//   pingpong_same_thread   two actors bounce one message; the runtime has one thread
//   pingpong_cross_thread  the same on a two-thread pool
//   fanin                  8 senders burst 250k messages each into one receiver, two threads
//   request_reply          one client makes sequential requests to one server, two threads
//
// Output: one `RESULT <name> <value> <unit>` line per measurement and ratio.

#include <utility>  // before Asio: Boost 1.74's Asio under C++20 needs it

#include <fmt/format.h>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <caf/all.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"

namespace asio = boost::asio;

namespace {

using mrs::bench::Clock;
using mrs::bench::result;
using mrs::bench::seconds_since;

struct Config {
  std::int64_t round_trips = 1'000'000;
  int fanin_senders = 8;
  std::int64_t fanin_per_sender = 250'000;
  std::int64_t requests = 300'000;
  int reps = 5;
};

// Median of `reps` runs of `fn`, which returns the messages per second of one run.
double median_of(int reps, const std::function<double()>& fn) {
  std::vector<double> v;
  for (int i = 0; i < reps; ++i) v.push_back(fn());
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// ---------------------------------------------------------------------------------------------
// MRS actors.

namespace mrs_bench {

using namespace mrs::actors;

struct Ball {
  std::int64_t n;
};
using PlayerProtocol = std::variant<Ball>;

// The bouncer learns its peer from its first message, then counts deliveries.
struct Serve {
  Address<PlayerProtocol> to;
};
using ServerProtocol = std::variant<Ball, Serve>;

class Bouncer : public Actor<ServerProtocol> {
 public:
  Bouncer(std::int64_t total, std::promise<void>* done) : total_(total), done_(done) {}
  void on(Serve s) {
    peer_ = s.to;
    peer_.send(Ball{0});
  }
  void on(Ball b) {
    // Counts messages: each Ball is one delivery; `total_` deliveries end the run.
    if (b.n + 1 >= total_) {
      done_->set_value();
      return;
    }
    peer_.send(Ball{b.n + 1});
  }

 private:
  std::int64_t total_;
  std::promise<void>* done_;
  Address<PlayerProtocol> peer_;
};

class Echo : public Actor<PlayerProtocol> {
 public:
  explicit Echo(Address<ServerProtocol> back) : back_(std::move(back)) {}
  void on(Ball b) { back_.send(Ball{b.n + 1}); }

 private:
  Address<ServerProtocol> back_;
};

double pingpong(std::size_t threads, std::int64_t round_trips) {
  ThreadPoolRuntime rt(threads);
  std::promise<void> done;
  auto fut = done.get_future();
  const std::int64_t messages = 2 * round_trips;
  auto bouncer = rt.spawn<Bouncer>({.name = "bouncer"}, messages, &done);
  auto echo = rt.spawn<Echo>({.name = "echo"}, bouncer);
  const auto t0 = Clock::now();
  bouncer.send(Serve{echo});
  fut.wait();
  const double s = seconds_since(t0);
  rt.shutdown();
  return static_cast<double>(messages) / s;
}

struct Tick {};
using SinkProtocol = std::variant<Tick>;
class Sink : public Actor<SinkProtocol> {
 public:
  Sink(std::int64_t total, std::promise<void>* done) : total_(total), done_(done) {}
  void on(Tick) {
    if (++count_ == total_) done_->set_value();
  }

 private:
  std::int64_t total_;
  std::int64_t count_ = 0;
  std::promise<void>* done_;
};

struct Burst {};
using SenderProtocol = std::variant<Burst>;
class Sender : public Actor<SenderProtocol> {
 public:
  Sender(Address<SinkProtocol> sink, std::int64_t n) : sink_(std::move(sink)), n_(n) {}
  void on(Burst) {
    for (std::int64_t i = 0; i < n_; ++i) sink_.send(Tick{});
  }

 private:
  Address<SinkProtocol> sink_;
  std::int64_t n_;
};

double fanin(int senders, std::int64_t per_sender) {
  ThreadPoolRuntime rt(2);
  std::promise<void> done;
  auto fut = done.get_future();
  const std::int64_t total = senders * per_sender;
  auto sink = rt.spawn<Sink>({.name = "sink"}, total, &done);
  std::vector<Address<SenderProtocol>> all;
  for (int i = 0; i < senders; ++i) all.push_back(rt.spawn<Sender>({}, sink, per_sender));
  rt.wait_idle(std::chrono::seconds(10));
  const auto t0 = Clock::now();
  for (auto& s : all) s.send(Burst{});
  fut.wait();
  const double s = seconds_since(t0);
  rt.shutdown();
  return static_cast<double>(total) / s;
}

struct Add {
  using Reply = std::int64_t;
  std::int64_t n;
};
using ServerP = std::variant<Add>;
class Server : public Actor<ServerP> {
 public:
  std::int64_t on(Add a) { return a.n + 1; }
};

struct Start {};
using ClientP = std::variant<Start>;
class Client : public Actor<ClientP> {
 public:
  Client(Address<ServerP> server, std::int64_t total, std::promise<void>* done)
      : server_(std::move(server)), total_(total), done_(done) {}
  void on(Start) { next(0); }

 private:
  void next(std::int64_t n) {
    if (n >= total_) {
      done_->set_value();
      return;
    }
    request(server_, Add{n}, std::chrono::seconds(60),
            [this](Reply<std::int64_t> r) { next(r ? *r : total_); });
  }
  Address<ServerP> server_;
  std::int64_t total_;
  std::promise<void>* done_;
};

double request_reply(std::int64_t requests) {
  ThreadPoolRuntime rt(2);
  std::promise<void> done;
  auto fut = done.get_future();
  auto server = rt.spawn<Server>({.name = "server"});
  auto client = rt.spawn<Client>({.name = "client"}, server, requests, &done);
  rt.wait_idle(std::chrono::seconds(10));
  const auto t0 = Clock::now();
  client.send(Start{});
  fut.wait();
  const double s = seconds_since(t0);
  rt.shutdown();
  return static_cast<double>(requests) / s;
}

}  // namespace mrs_bench

// ---------------------------------------------------------------------------------------------
// Raw Asio strands: the floor under any strand-based runtime.

namespace asio_bench {

using Strand = asio::strand<asio::io_context::executor_type>;

struct PingPong {
  Strand a;
  Strand b;
  std::int64_t total;
  std::promise<void> done;

  void hit(bool on_a, std::int64_t n) {
    if (n >= total) {
      done.set_value();
      return;
    }
    asio::post(on_a ? b : a, [this, on_a, n] { hit(!on_a, n + 1); });
  }
};

double run_on(asio::io_context& io, std::size_t threads, const std::function<void()>& start,
              std::future<void>& fut, std::int64_t messages) {
  auto work = asio::make_work_guard(io);
  std::vector<std::thread> pool;
  for (std::size_t i = 0; i < threads; ++i) pool.emplace_back([&] { io.run(); });
  const auto t0 = Clock::now();
  start();
  fut.wait();
  const double s = seconds_since(t0);
  work.reset();
  io.stop();
  for (auto& t : pool) t.join();
  return static_cast<double>(messages) / s;
}

double pingpong(std::size_t threads, std::int64_t round_trips) {
  asio::io_context io(static_cast<int>(threads));
  PingPong pp{asio::make_strand(io.get_executor()),
              asio::make_strand(io.get_executor()),
              2 * round_trips,
              {}};
  auto fut = pp.done.get_future();
  return run_on(
      io, threads, [&] { asio::post(pp.a, [&] { pp.hit(true, 0); }); }, fut, 2 * round_trips);
}

double fanin(int senders, std::int64_t per_sender) {
  asio::io_context io(2);
  Strand sink = asio::make_strand(io.get_executor());
  std::vector<Strand> from;
  for (int i = 0; i < senders; ++i) from.push_back(asio::make_strand(io.get_executor()));
  const std::int64_t total = senders * per_sender;
  std::int64_t count = 0;  // touched only on the sink strand
  std::promise<void> done;
  auto fut = done.get_future();
  auto start = [&] {
    for (auto& s : from) {
      asio::post(s, [&] {
        for (std::int64_t i = 0; i < per_sender; ++i) {
          asio::post(sink, [&] {
            if (++count == total) done.set_value();
          });
        }
      });
    }
  };
  return run_on(io, 2, start, fut, total);
}

struct ReqRep {
  Strand client;
  Strand server;
  std::int64_t total;
  std::promise<void> done;

  void next(std::int64_t n) {
    if (n >= total) {
      done.set_value();
      return;
    }
    // The request carries its reply continuation, as a request/reply API must.
    std::function<void(std::int64_t)> reply = [this](std::int64_t r) {
      asio::post(client, [this, r] { next(r); });
    };
    asio::post(server, [n, reply = std::move(reply)] { reply(n + 1); });
  }
};

double request_reply(std::int64_t requests) {
  asio::io_context io(2);
  ReqRep rr{
      asio::make_strand(io.get_executor()), asio::make_strand(io.get_executor()), requests, {}};
  auto fut = rr.done.get_future();
  return run_on(
      io, 2, [&] { asio::post(rr.client, [&] { rr.next(0); }); }, fut, requests);
}

}  // namespace asio_bench

// ---------------------------------------------------------------------------------------------
// CAF 0.17, as shipped by Debian (libcaf-dev).

namespace caf_bench {

// The system keeps a reference to its config: keep both together, config first.
struct System {
  explicit System(std::size_t threads) : cfg(make_config(threads)), sys(cfg) {}
  static caf::actor_system_config make_config(std::size_t threads) {
    caf::actor_system_config c;
    c.set("scheduler.max-threads", threads);
    return c;
  }
  caf::actor_system_config cfg;
  caf::actor_system sys;
};

caf::behavior echo(caf::event_based_actor* self) {
  return {[=](std::int64_t n) {
    self->send(caf::actor_cast<caf::actor>(self->current_sender()), n + 1);
  }};
}

caf::behavior bouncer(caf::event_based_actor* self, caf::actor peer, std::int64_t total,
                      std::promise<void>* done) {
  self->send(peer, std::int64_t{0});
  return {[=](std::int64_t n) {
    if (n + 1 >= total) {
      done->set_value();
      self->quit();
      return;
    }
    self->send(peer, n + 1);
  }};
}

double pingpong(std::size_t threads, std::int64_t round_trips) {
  System holder(threads);
  auto& sys = holder.sys;
  std::promise<void> done;
  auto fut = done.get_future();
  auto e = sys.spawn(echo);
  const auto t0 = Clock::now();
  sys.spawn(bouncer, e, 2 * round_trips, &done);
  fut.wait();
  const double s = seconds_since(t0);
  caf::anon_send_exit(e, caf::exit_reason::user_shutdown);
  return static_cast<double>(2 * round_trips) / s;
}

caf::behavior sink(caf::event_based_actor* self, std::int64_t total, std::promise<void>* done) {
  auto count = std::make_shared<std::int64_t>(0);
  return {[=](std::int64_t) {
    if (++*count == total) {
      done->set_value();
      self->quit();
    }
  }};
}

caf::behavior sender(caf::event_based_actor* self, caf::actor to, std::int64_t n) {
  return {[=](const std::string&) {
    for (std::int64_t i = 0; i < n; ++i) self->send(to, i);
    self->quit();
  }};
}

double fanin(int senders, std::int64_t per_sender) {
  System holder(2);
  auto& sys = holder.sys;
  std::promise<void> done;
  auto fut = done.get_future();
  const std::int64_t total = senders * per_sender;
  auto s = sys.spawn(sink, total, &done);
  std::vector<caf::actor> from;
  for (int i = 0; i < senders; ++i) from.push_back(sys.spawn(sender, s, per_sender));
  const auto t0 = Clock::now();
  for (auto& f : from) caf::anon_send(f, std::string("go"));
  fut.wait();
  return static_cast<double>(total) / seconds_since(t0);
}

caf::behavior server() {
  return {[](std::int64_t n) { return n + 1; }};
}

class Client : public caf::event_based_actor {
 public:
  Client(caf::actor_config& cfg, caf::actor srv, std::int64_t total, std::promise<void>* signal)
      : caf::event_based_actor(cfg), server_(std::move(srv)), total_(total), done_(signal) {}
  caf::behavior make_behavior() override {
    return {[this](const std::string&) { next(0); }};
  }

 private:
  void next(std::int64_t n) {
    if (n >= total_) {
      done_->set_value();
      quit();
      return;
    }
    request(server_, std::chrono::seconds(60), n).then([this](std::int64_t r) { next(r); });
  }
  caf::actor server_;
  std::int64_t total_;
  std::promise<void>* done_;
};

double request_reply(std::int64_t requests) {
  System holder(2);
  auto& sys = holder.sys;
  std::promise<void> done;
  auto fut = done.get_future();
  auto srv = sys.spawn(server);
  auto client = sys.spawn<Client>(srv, requests, &done);
  const auto t0 = Clock::now();
  caf::anon_send(client, std::string("go"));
  fut.wait();
  const double s = seconds_since(t0);
  caf::anon_send_exit(srv, caf::exit_reason::user_shutdown);
  return static_cast<double>(requests) / s;
}

}  // namespace caf_bench

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  CLI::App app{"Actor runtime throughput: MRS vs raw Asio strands vs CAF 0.17, same run"};
  app.add_option("--round-trips", cfg.round_trips, "Ping-pong round trips per run");
  app.add_option("--requests", cfg.requests, "Sequential requests per run");
  app.add_option("--fanin-per-sender", cfg.fanin_per_sender, "Messages per fan-in sender");
  app.add_option("--reps", cfg.reps, "Runs per case; the median is reported")
      ->check(CLI::PositiveNumber);
  std::string only;
  app.add_option("--only", only,
                 "Run one measurement and print it, e.g. pingpong_same_thread_mrs (for profiling)");
  CLI11_PARSE(app, argc, argv);

  if (!only.empty()) {
    const std::map<std::string, std::function<double()>> cases{
        {"pingpong_same_thread_mrs", [&] { return mrs_bench::pingpong(1, cfg.round_trips); }},
        {"pingpong_cross_thread_mrs", [&] { return mrs_bench::pingpong(2, cfg.round_trips); }},
        {"fanin_mrs", [&] { return mrs_bench::fanin(cfg.fanin_senders, cfg.fanin_per_sender); }},
        {"request_reply_mrs", [&] { return mrs_bench::request_reply(cfg.requests); }},
    };
    const auto it = cases.find(only);
    if (it == cases.end()) {
      fmt::print(stderr, "bench_actors: unknown case '{}'\n", only);
      return 2;
    }
    result(only, median_of(cfg.reps, it->second), "1/s");
    return 0;
  }

  fmt::print("bench_actors: {} hardware threads, median of {} runs\n",
             std::thread::hardware_concurrency(), cfg.reps);

  const double mrs_same =
      median_of(cfg.reps, [&] { return mrs_bench::pingpong(1, cfg.round_trips); });
  const double asio_same =
      median_of(cfg.reps, [&] { return asio_bench::pingpong(1, cfg.round_trips); });
  const double caf_same =
      median_of(cfg.reps, [&] { return caf_bench::pingpong(1, cfg.round_trips); });
  result("pingpong_same_thread_mrs", mrs_same, "msgs/s");
  result("pingpong_same_thread_asio", asio_same, "msgs/s");
  result("pingpong_same_thread_caf", caf_same, "msgs/s");

  const double mrs_cross =
      median_of(cfg.reps, [&] { return mrs_bench::pingpong(2, cfg.round_trips); });
  const double asio_cross =
      median_of(cfg.reps, [&] { return asio_bench::pingpong(2, cfg.round_trips); });
  const double caf_cross =
      median_of(cfg.reps, [&] { return caf_bench::pingpong(2, cfg.round_trips); });
  result("pingpong_cross_thread_mrs", mrs_cross, "msgs/s");
  result("pingpong_cross_thread_asio", asio_cross, "msgs/s");
  result("pingpong_cross_thread_caf", caf_cross, "msgs/s");

  const double mrs_fan = median_of(
      cfg.reps, [&] { return mrs_bench::fanin(cfg.fanin_senders, cfg.fanin_per_sender); });
  const double asio_fan = median_of(
      cfg.reps, [&] { return asio_bench::fanin(cfg.fanin_senders, cfg.fanin_per_sender); });
  const double caf_fan = median_of(
      cfg.reps, [&] { return caf_bench::fanin(cfg.fanin_senders, cfg.fanin_per_sender); });
  result("fanin_mrs", mrs_fan, "msgs/s");
  result("fanin_asio", asio_fan, "msgs/s");
  result("fanin_caf", caf_fan, "msgs/s");

  const double mrs_rr = median_of(cfg.reps, [&] { return mrs_bench::request_reply(cfg.requests); });
  const double asio_rr =
      median_of(cfg.reps, [&] { return asio_bench::request_reply(cfg.requests); });
  const double caf_rr = median_of(cfg.reps, [&] { return caf_bench::request_reply(cfg.requests); });
  result("request_reply_mrs", mrs_rr, "req/s");
  result("request_reply_asio", asio_rr, "req/s");
  result("request_reply_caf", caf_rr, "req/s");

  result("pingpong_same_thread_vs_asio", mrs_same / asio_same, "x");
  result("pingpong_cross_thread_vs_caf", mrs_cross / caf_cross, "x");
  result("pingpong_cross_thread_vs_asio", mrs_cross / asio_cross, "x");
  result("fanin_vs_caf", mrs_fan / caf_fan, "x");
  result("request_reply_vs_caf", mrs_rr / caf_rr, "x");
  return 0;
}
