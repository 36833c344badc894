// bench_deduction: the Task Deduction Component's speed.
//
//   trace_engine_events_per_s   CompiledTaskNet::on_event alone, one core, metal-part net,
//                               grasp/release cycles ending in each of its outcomes
//   pipeline_events_per_s       physical events through detector -> messenger -> manager ->
//                               interpreter on ThreadPoolRuntime(2), many objects and operators
//   pipeline_p50/p99_latency_us physical release sent -> task description received, at half the
//                               measured throughput, each operator sending --pace-burst events
//                               (24) per wake-up, the operators' wake-ups staggered
//   ..._until_drained           the same with stages that gather events until their mailbox
//                               runs empty (no kMaxStageBatch): the baseline, in the same run
//   reachability_states_per_s   analyse_reachability (exploration, bounds, deadlocks, liveness)
//                               on the six models of $MRS_SHARED_DATA/mcc-large
//   reachability_bytes_per_state_MODEL   its peak resident memory over the resident memory
//                               before it, over the states (the larger of the two runs)
//
//   machine_stall_pct           before the pipeline runs: two threads that only read the clock
//   machine_stalls_over_1ms     for 3 s; the share of their time in gaps of over 50 us between
//                               two readings, and how many gaps were over 1 ms (what the
//                               machine, not the pipeline, adds to a latency's tail)
//
// With --overload instead: the pipeline's throughput R is measured as above, then a thread of 8
// operators floods it at 10 R (admission limit 4096 events in the pipeline, detector mailbox
// 4096), not retrying what is refused, once with N events and once with 4N:
//   overload_offered_over_handled   offered events per second over handled events per second
//   overload_refused, overload_rejected   refused at admission; rejected with a reason
//   overload_peak_rss_mb_{short,long}     peak RSS during each flood
//   overload_rss_growth_mb_{short,long}   that peak over the RSS when the flood began (bounded:
//                                         the long flood's is no larger than the short one's)
//   overload_events_unaccounted     taken - (drags + traced + rejected), both floods (must be 0)
//
// Output: `RESULT <name> <value> <unit>` lines.

#include <fmt/format.h>

#include <malloc.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <future>
#include <thread>

#include <spdlog/spdlog.h>

#include "bench_common.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace {

using mrs::bench::Clock;
using mrs::bench::peak_rss_mb;
using mrs::bench::result;
using mrs::bench::rss_mb;
using mrs::bench::seconds_since;
using namespace mrs;

std::shared_ptr<const deduction::CompiledTaskNet> metal_part_net(const std::string& source_dir) {
  auto tn = deduction::load_task_net_file(source_dir + "/config/nets/metal_part.yaml");
  if (!tn) throw std::runtime_error(tn.error().to_string());
  auto c = deduction::CompiledTaskNet::build(std::move(*tn));
  if (!c) throw std::runtime_error(c.error().to_string());
  return *c;
}

// Two threads that only read the clock for `seconds`: the time they lost in gaps of over 50 us
// (the thread not running), as a share of their time, and the gaps of over 1 ms.
struct ClockGaps {
  double stall_pct = 0;
  int over_1ms = 0;
};
ClockGaps clock_gaps(double seconds) {
  std::atomic<std::int64_t> lost_ns{0};
  std::atomic<int> long_gaps{0};
  auto reader = [&] {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(seconds));
    auto last = Clock::now();
    for (auto now = last; now < end; last = now) {
      now = Clock::now();
      const auto gap = std::chrono::duration_cast<std::chrono::nanoseconds>(now - last).count();
      if (gap > 50'000) lost_ns += gap;
      if (gap > 1'000'000) ++long_gaps;
    }
  };
  std::thread a(reader), b(reader);
  a.join();
  b.join();
  return {100.0 * static_cast<double>(lost_ns.load()) / (2 * seconds * 1e9), long_gaps.load()};
}

// Position answers decided up front, cycling through the net's four release outcomes.
class CyclingConditions final : public deduction::ConditionEvaluator {
 public:
  int outcome = 0;  // 0 two at welding, 1 one at welding, 2 inside workspace, 3 outside
  bool holds(const std::string& c) override {
    switch (c[0]) {
      case 'T':
        return outcome == 0;  // TwoObjectsInWeldingPosition
      case 'O':
        return outcome == 1;  // OneObjectInWeldingPosition
      case 'I':
        return outcome == 2;  // InsideWorkspace
      default:
        return false;
    }
  }
};

double trace_engine(const deduction::CompiledTaskNet& net, std::uint64_t events) {
  CyclingConditions cond;
  auto state = net.initial_state();
  std::uint64_t actions = 0;
  const auto t0 = Clock::now();
  for (std::uint64_t i = 0; i < events; i += 2) {
    cond.outcome = static_cast<int>((i >> 1) & 3);
    const auto g = net.on_event(state, deduction::LogicalEvent::kGrasp, cond);
    const auto r = net.on_event(g.state, deduction::LogicalEvent::kRelease, cond);
    state = r.state;
    actions += r.action_count;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (actions != events / 4) throw std::runtime_error("trace engine produced the wrong actions");
  return static_cast<double>(events) / s;
}

struct Probe {
  std::atomic<std::uint64_t> tasks{0};
  std::atomic<std::uint64_t> rejected{0};
  std::uint64_t expected = 0;
  std::promise<void> done;
  std::vector<Clock::time_point> sent;  // by event seq, written before the event is sent
  std::vector<double> latency_us;       // written by the probe actor only
};

using ProbeProtocol = std::variant<core::TaskDescription, core::RejectedEvent>;
class ProbeActor : public actors::Actor<ProbeProtocol> {
 public:
  explicit ProbeActor(Probe* p) : p_(p) {}
  void on(core::TaskDescription t) {
    if (!p_->sent.empty()) {
      p_->latency_us.push_back(
          std::chrono::duration<double, std::micro>(Clock::now() - p_->sent[t.event_seq]).count());
    }
    if (p_->tasks.fetch_add(1) + 1 == p_->expected) p_->done.set_value();
  }
  void on(core::RejectedEvent) { p_->rejected.fetch_add(1); }

 private:
  Probe* p_;
};

struct PipelineRun {
  double events_per_s = 0;
  double p50_us = 0;
  double p99_us = 0;
  std::uint64_t rejected = 0;
};

// Replays one operator's script: select and release each of its objects in turn, 64 events per
// handler (as an operator-script actor of the runner would). Paced to a rate if set: each
// handler sends what is due by now, then sleeps on a timer (never busy-waits a pool thread)
// until its next pace_burst events are due. The operators' wake-ups are staggered (operator o of
// K wakes when its count reaches a multiple of pace_burst plus o * pace_burst / K), so the
// detector sees a few events every few microseconds, not every operator's burst at once.
std::uint64_t pace_burst = 24;  // --pace-burst
struct Continue {};
using OperatorProtocol = std::variant<Continue>;
class OperatorActor : public actors::Actor<OperatorProtocol> {
 public:
  OperatorActor(std::string op, std::vector<std::string> objects, std::uint64_t events,
                std::uint64_t first_seq, std::uint64_t seq_stride, double rate_per_s,
                Clock::time_point t0, Probe* probe, actors::Address<deduction::DetectorProtocol> d)
      : op_(std::move(op)),
        objects_(std::move(objects)),
        events_(events),
        seq_(first_seq),
        stride_(seq_stride),
        rate_(rate_per_s),
        t0_(t0),
        probe_(probe),
        detector_(std::move(d)) {}
  void on(Continue) {
    const Eigen::Vector3d goal{0.5, 0.2, 0.0};
    const auto now = Clock::now();
    for (int n = 0; n < 64 && sent_ < events_; ++n, ++sent_) {
      const bool select = sent_ % 2 == 0;
      const auto& obj = objects_[(sent_ / 2) % objects_.size()];
      if (rate_ > 0) {
        if (due(sent_) > now) break;
        probe_->sent[seq_] = Clock::now();
      }
      const auto status = detector_.send(core::PhysicalEvent{
          seq_, 0.0, op_,
          select ? core::PhysicalEvent::Kind::kSelect : core::PhysicalEvent::Kind::kRelease, obj,
          goal});
      if (status == actors::SendStatus::kMailboxFull) {
        // Backpressure: the detector's bounded mailbox is full; try this event again shortly.
        ++retries_;
        after(std::chrono::microseconds(50), [this] { self().send(Continue{}); });
        return;
      }
      seq_ += stride_;
    }
    if (sent_ >= events_) return;
    if (rate_ > 0) {
      // The next wake-up: the first index at or after the next unsent one on this operator's
      // staggered grid.
      const std::uint64_t phase = (seq_ - 1) % stride_ * pace_burst / stride_;
      const std::uint64_t wake = sent_ + (phase + pace_burst - sent_ % pace_burst) % pace_burst;
      const auto delay = due(std::min(wake, events_ - 1)) - Clock::now();
      after(std::max(delay, Clock::duration::zero()), [this] { self().send(Continue{}); });
    } else {
      self().send(Continue{});
    }
  }

 private:
  // When this operator's event number `k` (counting from 0) is due.
  Clock::time_point due(std::uint64_t k) const {
    const auto seq = static_cast<double>(seq_ + (k - sent_) * stride_);
    return t0_ +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seq / rate_));
  }

  std::string op_;
  std::vector<std::string> objects_;
  std::uint64_t events_;
  std::uint64_t sent_ = 0;
  std::uint64_t retries_ = 0;
  std::uint64_t seq_;
  std::uint64_t stride_;
  double rate_;
  Clock::time_point t0_;
  Probe* probe_;
  actors::Address<deduction::DetectorProtocol> detector_;
};

// `rate_per_s` 0: as fast as possible; otherwise events are paced to that rate in total.
PipelineRun pipeline(std::shared_ptr<const deduction::CompiledTaskNet> net, int operators,
                     int objects_per_operator, std::uint64_t events, double rate_per_s,
                     std::size_t max_batch = deduction::kMaxStageBatch) {
  actors::ThreadPoolRuntime rt(2);
  auto db = *deduction::TaskDBase::build({std::move(net)});
  Probe probe;
  const std::uint64_t per_operator = events / static_cast<std::uint64_t>(operators) / 2 * 2;
  events = per_operator * static_cast<std::uint64_t>(operators);
  probe.expected = events / 2;
  if (rate_per_s > 0) probe.sent.resize(events + 1);
  probe.latency_us.reserve(events / 2);
  auto sink = rt.spawn<ProbeActor>({.name = "probe"}, &probe);
  // The detector's mailbox is bounded, as a cell under load should be: operators back off.
  auto p = deduction::spawn_deduction(rt, db, std::make_shared<core::OpenWorld>(), sink, sink, 4096,
                                      0, {}, max_batch);
  std::vector<std::vector<std::string>> names(static_cast<std::size_t>(operators));
  for (int o = 0; o < operators; ++o) {
    for (int k = 0; k < objects_per_operator; ++k) {
      names[static_cast<std::size_t>(o)].push_back(fmt::format("part_{}_{}", o, k));
      p.detector.send(
          core::ObjectCreated{names[static_cast<std::size_t>(o)].back(), "metal_part", false, {}});
    }
  }
  rt.wait_idle(std::chrono::seconds(10));
  auto fut = probe.done.get_future();
  const auto t0 = Clock::now();
  // Operator o sends sequence numbers o+1, o+1+K, o+1+2K...: one global order for pacing.
  std::vector<actors::Address<OperatorProtocol>> ops;
  for (int o = 0; o < operators; ++o) {
    ops.push_back(rt.spawn<OperatorActor>(
        {.name = fmt::format("operator_{}", o)}, fmt::format("op{}", o),
        names[static_cast<std::size_t>(o)], per_operator, static_cast<std::uint64_t>(o) + 1,
        static_cast<std::uint64_t>(operators), rate_per_s, t0, &probe, p.detector));
  }
  for (auto& op : ops) op.send(Continue{});
  fut.wait();
  PipelineRun run;
  run.events_per_s =
      static_cast<double>(events) / std::chrono::duration<double>(Clock::now() - t0).count();
  run.rejected = probe.rejected.load();
  rt.shutdown();
  if (!probe.latency_us.empty()) {
    auto& l = probe.latency_us;
    std::sort(l.begin(), l.end());
    run.p50_us = l[l.size() / 2];
    run.p99_us = l[l.size() * 99 / 100];
  }
  return run;
}

// The flood comes from a thread of its own, as a user interface's would, not from actors on
// the pipeline's two pool threads (which it would starve). It cycles over the operators and
// their objects (select, drag, release), paced to `rate_per_s`; what the detector's full
// mailbox refuses is counted and not sent again, as an operator whose click is refused moves on.
struct FloodCounts {
  std::uint64_t offered = 0, refused = 0;
};
FloodCounts flood(const std::vector<std::vector<std::string>>& names, std::uint64_t events,
                  double rate_per_s, Clock::time_point t0, const deduction::DeductionPipeline& p) {
  FloodCounts c;
  const auto operators = names.size();
  std::vector<std::string> ops;
  for (std::size_t o = 0; o < operators; ++o) ops.push_back(fmt::format("op{}", o));
  for (std::uint64_t i = 0; i < events; ++i) {
    if ((i & 63) == 0) {
      while (static_cast<double>(i) > rate_per_s * seconds_since(t0)) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    }
    const std::size_t o = i % operators;
    const std::uint64_t k = i / operators;  // this operator's kth event
    const auto kind = k % 3 == 0   ? core::PhysicalEvent::Kind::kSelect
                      : k % 3 == 1 ? core::PhysicalEvent::Kind::kDrag
                                   : core::PhysicalEvent::Kind::kRelease;
    const auto& obj = names[o][(k / 3) % names[o].size()];
    ++c.offered;
    if (!p.admission->try_enter()) {
      ++c.refused;
      continue;
    }
    if (p.detector.send(core::PhysicalEvent{i + 1,
                                            0.0,
                                            ops[o],
                                            kind,
                                            obj,
                                            {0.5, 0.2, 0.0},
                                            Eigen::Quaterniond::Identity(),
                                            true}) != actors::SendStatus::kOk) {
      p.admission->leave();
      ++c.refused;
    }
  }
  return c;
}

struct OverloadRun {
  double offered_per_s = 0, handled_per_s = 0, peak_rss_mb = 0, rss_growth_mb = 0;
  std::uint64_t offered = 0, refused = 0, taken = 0, rejected = 0;
  std::int64_t unaccounted = 0;
};

OverloadRun overload(std::shared_ptr<const deduction::CompiledTaskNet> net, std::uint64_t events,
                     double rate_per_s) {
  constexpr int kOperators = 8;
  constexpr int kObjects = 100;
  malloc_trim(0);  // give back what earlier runs freed, then reset the peak RSS
  bench::reset_peak_rss();
  const double rss_before = rss_mb();
  actors::ThreadPoolRuntime rt(2);
  auto db = *deduction::TaskDBase::build({std::move(net)});
  Probe probe;
  probe.expected = ~std::uint64_t{0};
  auto sink = rt.spawn<ProbeActor>({.name = "probe"}, &probe);
  // At most 4096 events in the pipeline, and as many in the detector's mailbox.
  auto p = deduction::spawn_deduction(rt, db, std::make_shared<core::OpenWorld>(), sink, sink, 4096,
                                      4096);
  std::vector<std::vector<std::string>> names(kOperators);
  for (int o = 0; o < kOperators; ++o) {
    for (int k = 0; k < kObjects; ++k) {
      names[static_cast<std::size_t>(o)].push_back(fmt::format("part_{}_{}", o, k));
      p.detector.send(
          core::ObjectCreated{names[static_cast<std::size_t>(o)].back(), "metal_part", false, {}});
    }
  }
  rt.wait_idle(std::chrono::seconds(10));
  const auto created = p.accounting().received;  // ObjectCreated is no physical event: 0
  const auto t0 = Clock::now();
  FloodCounts counts;
  std::thread producer([&] { counts = flood(names, events, rate_per_s, t0, p); });
  // Sample the resident memory while the flood lasts.
  std::atomic<bool> done{false};
  std::thread sampler([&] {
    for (int n = 1; !done.load(); ++n) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (n % 50 == 0) fmt::print("  t={:.1f}s rss {:.1f} MiB\n", seconds_since(t0), rss_mb());
    }
  });
  producer.join();
  done = true;
  sampler.join();
  rt.wait_idle(std::chrono::minutes(10));
  const double flood_s = seconds_since(t0);
  for (const auto& m : rt.metrics()) {
    if (m.name.rfind("flood_", 0) != 0)
      fmt::print("  {}: mailbox high water {}\n", m.name, m.mailbox_high_water);
  }
  OverloadRun r;
  r.peak_rss_mb = peak_rss_mb();
  r.rss_growth_mb = r.peak_rss_mb - rss_before;
  const auto a = p.accounting();
  r.offered = counts.offered;
  r.refused = counts.refused;
  r.taken = r.offered - r.refused;
  r.rejected = probe.rejected.load();
  r.unaccounted = static_cast<std::int64_t>(r.taken) -
                  static_cast<std::int64_t>(a.drags + a.traced + r.rejected);
  if (a.received - created != r.taken)
    r.unaccounted += static_cast<std::int64_t>(a.received - created - r.taken);
  r.offered_per_s = static_cast<double>(r.offered) / flood_s;
  r.handled_per_s = static_cast<double>(a.received) / flood_s;
  rt.shutdown();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string source_dir = MRS_SOURCE_DIR;
  std::string data_dir = MRS_SHARED_DATA;
  std::uint64_t engine_events = 50'000'000;
  std::uint64_t pipeline_events = 2'000'000;
  int operators = 8;
  int objects = 100;
  bool skip_large = false;
  CLI::App app{"Task deduction speed: trace engine, actor pipeline, reachability"};
  app.add_option("--engine-events", engine_events, "Events for the trace engine");
  app.add_option("--pipeline-events", pipeline_events, "Physical events through the pipeline");
  app.add_option("--operators", operators, "Operators in the pipeline run");
  app.add_option("--objects-per-operator", objects, "Objects each operator moves");
  app.add_flag("--skip-large", skip_large, "Skip the mcc-large reachability runs");
  app.add_option("--pace-burst", pace_burst,
                 "At a paced rate, the events an operator sends per wake-up (staggered)")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--data", data_dir, "The shared data folder (with mcc-large/)");
  bool overload_mode = false;
  std::uint64_t flood_events = 4'000'000;
  app.add_flag(
      "--overload", overload_mode,
      "Instead: flood the pipeline at 10x its measured throughput, N then 4N events, at most 4096 "
      "admitted at a time; prints RESULT overload_* (fails unless nothing admitted is lost)");
  app.add_option("--flood-events", flood_events, "N for --overload")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto net = metal_part_net(source_dir);
  if (overload_mode) {
    spdlog::set_level(spdlog::level::err);  // a flood's rejections are counted, not logged
    const double capacity = pipeline(net, operators, objects, pipeline_events, 0).events_per_s;
    result("overload_capacity_events_per_s", capacity, "1/s");
    const auto a = overload(net, flood_events, 10 * capacity);
    const auto b = overload(net, 4 * flood_events, 10 * capacity);
    for (const auto* r : {&a, &b}) {
      fmt::print(
          "flood of {} events: {} refused at admission, {} taken, {} rejected with a reason; "
          "offered "
          "{:.3g}/s, handled {:.3g}/s; peak RSS {:.1f} MiB ({:+.1f} MiB over the flood)\n",
          r->offered, r->refused, r->taken, r->rejected, r->offered_per_s, r->handled_per_s,
          r->peak_rss_mb, r->rss_growth_mb);
    }
    result("overload_offered_over_capacity", b.offered_per_s / capacity, "x");
    result("overload_offered_over_handled", b.offered_per_s / b.handled_per_s, "x");
    result("overload_refused", static_cast<double>(a.refused + b.refused), "count");
    result("overload_rejected", static_cast<double>(a.rejected + b.rejected), "count");
    result("overload_peak_rss_mb_short", a.peak_rss_mb, "MiB");
    result("overload_peak_rss_mb_long", b.peak_rss_mb, "MiB");
    result("overload_rss_growth_mb_short", a.rss_growth_mb, "MiB");
    result("overload_rss_growth_mb_long", b.rss_growth_mb, "MiB");
    const auto off = std::abs(a.unaccounted) + std::abs(b.unaccounted);
    result("overload_events_unaccounted", static_cast<double>(off), "count");
    return off == 0 ? 0 : 1;
  }
  result("trace_engine_events_per_s", trace_engine(*net, engine_events), "1/s");

  const auto gaps = clock_gaps(3.0);
  result("machine_stall_pct", gaps.stall_pct, "%");
  result("machine_stalls_over_1ms", static_cast<double>(gaps.over_1ms), "count");

  // The pipeline as it runs (stages pass on at most kMaxStageBatch events at a time), then the
  // baseline in the same run: stages that gather everything until their mailbox runs empty.
  std::uint64_t rejected = 0;
  for (const std::size_t batch : {deduction::kMaxStageBatch, std::size_t{0}}) {
    const std::string suffix = batch == 0 ? "_until_drained" : "";
    const auto full = pipeline(net, operators, objects, pipeline_events, 0, batch);
    result("pipeline_events_per_s" + suffix, full.events_per_s, "1/s");
    const auto half =
        pipeline(net, operators, objects, pipeline_events / 4, full.events_per_s / 2, batch);
    result("pipeline_half_load_events_per_s" + suffix, half.events_per_s, "1/s");
    result("pipeline_p50_latency_us" + suffix, half.p50_us, "us");
    result("pipeline_p99_latency_us" + suffix, half.p99_us, "us");
    rejected += full.rejected + half.rejected;
  }
  result("pipeline_rejected_events", static_cast<double>(rejected), "count");

  if (!skip_large) {
    // Both cores, as the cell runs; then one thread, to show what the second core adds.
    std::uint64_t states = 0;
    double seconds = 0;
    double seconds_one_thread = 0;
    for (const char* model : {"Dekker-PT-015", "ResAllocation-PT-R003C010", "NeoElection-PT-3",
                              "Kanban-PT-00005", "FMS-PT-00005", "SwimmingPool-PT-02"}) {
      auto pt = deduction::read_pnml_file(data_dir + "/mcc-large/" + model + "/model.pnml");
      if (!pt) {
        fmt::print(stderr, "{}", pt.error().to_string());
        return 2;
      }
      // The exploration's own memory: the peak resident memory during it over the resident
      // memory before it (the net read, the program), reset before each run.
      double peak_growth_mb = 0;
      const auto timed = [&](unsigned threads) {
        malloc_trim(0);
        bench::reset_peak_rss();
        const double rss_before = rss_mb();
        const auto t0 = Clock::now();
        auto r = deduction::analyse_reachability(*pt, {.threads = threads});
        const double s = std::chrono::duration<double>(Clock::now() - t0).count();
        peak_growth_mb = std::max(peak_growth_mb, peak_rss_mb() - rss_before);
        return std::pair{std::move(r), s};
      };
      const auto [r, s] = timed(2);
      const auto [r1, s1] = timed(1);
      if (r1.states != r.states || r1.edges != r.edges || r1.live != r.live) {
        fmt::print(stderr, "{}: one thread and two disagree\n", model);
        return 1;
      }
      const double bytes_per_state = peak_growth_mb * 1024 * 1024 / static_cast<double>(r.states);
      fmt::print(
          "{}: {} states, {} edges, {:.2f} s on two threads, {:.2f} s on one, {:.1f} bytes per "
          "state\n",
          model, r.states, r.edges, s, s1, bytes_per_state);
      result(fmt::format("reachability_states_per_s_{}", model), static_cast<double>(r.states) / s,
             "1/s");
      result(fmt::format("reachability_bytes_per_state_{}", model), bytes_per_state, "B");
      states += r.states;
      seconds += s;
      seconds_one_thread += s1;
    }
    result("reachability_states_per_s", static_cast<double>(states) / seconds, "1/s");
    result("reachability_states_per_s_one_thread", static_cast<double>(states) / seconds_one_thread,
           "1/s");
  }
  return 0;
}
