// The deduction pipeline (detector -> messenger -> manager -> interpreter) on the deterministic
// runtime, replaying the thesis's case study and invalid operator sequences under many seeds.

#include "mrs/deduction/deduction_actors.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <map>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/deduction/task_net_yaml.hpp"
#include "support/collector.hpp"
#include "support/trace.hpp"
#include "support/world_fakes.hpp"

namespace mrs::deduction {
namespace {

using core::PhysicalEvent;
using Kind = core::PhysicalEvent::Kind;

using testing::PointWorld;
using Task = core::TaskDescription;
using Rejected = core::RejectedEvent;
using Inbox = testing::Inbox<Task, Rejected>;

const Eigen::Vector3d kPallet = PointWorld::kPallet;
const Eigen::Vector3d kOutside = PointWorld::kOutside;

std::shared_ptr<const TaskDBase> metal_part_db() {
  auto tn = load_task_net_file(std::string(MRS_SOURCE_DIR) + "/config/nets/metal_part.yaml");
  EXPECT_TRUE(tn);
  auto compiled = CompiledTaskNet::build(std::move(*tn));
  return *TaskDBase::build({*compiled});
}

// Runs a script of events; `world_updates` moves wireframes as the runner would before the event
// with that index is sent.
class Cell {
 public:
  explicit Cell(std::uint64_t seed) : rt(seed), world(std::make_shared<PointWorld>()) {
    auto sink = testing::collect<Task, Rejected>(rt);
    out = sink.inbox;
    p = spawn_deduction(rt, metal_part_db(), world, sink.address, sink.address);
    for (const char* o : {"metal_part_1", "metal_part_2", "obstacle"}) {
      p.detector.send(core::ObjectCreated{
          o, std::string(o) == "obstacle" ? "obstacle" : "metal_part", false, {}});
    }
    rt.run_until_idle();
  }
  void event(Kind k, const std::string& object, Eigen::Vector3d at = Eigen::Vector3d::Zero(),
             const std::string& op = "op1") {
    if (k != Kind::kSelect) world->wireframes[object] = at;
    p.detector.send(PhysicalEvent{++seq, static_cast<double>(seq), op, k, object, at});
    rt.run_until_idle();
  }
  void move(const std::string& object, Eigen::Vector3d to, const std::string& op = "op1") {
    event(Kind::kSelect, object, {}, op);
    event(Kind::kDrag, object, to, op);
    event(Kind::kRelease, object, to, op);
  }

  actors::DeterministicRuntime rt;
  std::shared_ptr<PointWorld> world;
  std::shared_ptr<Inbox> out;
  DeductionPipeline p;
  std::uint64_t seq = 0;
};

TEST(DeductionPipelineTest, CaseStudyDeducesWeldThenMoveOfTheComposite) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Cell cell(seed);
    cell.move("metal_part_1", PointWorld::kWelding);  // 5.3: one part there, no action
    EXPECT_TRUE(cell.out->of<Task>().empty());
    cell.move("metal_part_2", PointWorld::kWelding);  // 5.3: the second part: weld
    ASSERT_EQ(cell.out->of<Task>().size(), 1U) << "seed " << seed;
    const auto& weld = cell.out->of<Task>()[0];
    EXPECT_EQ(weld.action, "Weld_Metal_Part");
    EXPECT_EQ(weld.objects, (std::vector<std::string>{"metal_part_1", "metal_part_2"}));
    EXPECT_EQ(weld.seq, 1U);
    // The weld makes a composite, which starts in Welding Position (thesis 5.4).
    cell.world->wireframes.erase("metal_part_1");
    cell.world->wireframes.erase("metal_part_2");
    cell.p.detector.send(
        core::ObjectCreated{"composite_1", "composite", true, {"metal_part_1", "metal_part_2"}});
    cell.move("composite_1", kPallet);
    ASSERT_EQ(cell.out->of<Task>().size(), 2U);
    EXPECT_EQ(cell.out->of<Task>()[1].action, "Move_Metal_Part");
    EXPECT_EQ(cell.out->of<Task>()[1].objects, std::vector<std::string>{"composite_1"});
    ASSERT_TRUE(cell.out->of<Task>()[1].goal);
    EXPECT_TRUE(cell.out->of<Task>()[1].goal->isApprox(kPallet));
    EXPECT_TRUE(cell.out->of<Rejected>().empty());
    // The parts are gone: moving one is an unknown object now, and the reason names the
    // composite to drag.
    cell.event(Kind::kSelect, "metal_part_1");
    ASSERT_EQ(cell.out->of<Rejected>().size(), 1U);
    EXPECT_EQ(cell.out->of<Rejected>()[0].reason,
              "unknown object: metal_part_1 is now part of composite_1; drag composite_1 to move "
              "it");
    cell.event(Kind::kSelect, "no_such_part");
    ASSERT_EQ(cell.out->of<Rejected>().size(), 2U);
    EXPECT_EQ(cell.out->of<Rejected>()[1].reason, "unknown object");
  }
}

// A weld names exactly two parts: a part is a partner only while it is in no task that has not
// ended (issue: a plan whenever one exists). A third part released beside a pair is a move; once
// a task ends, its parts are partners again.
TEST(DeductionPipelineTest, AWeldNamesTwoFreePartsAndAThirdPartBesideAPairIsAMove) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Cell cell(seed);
    for (const char* o : {"metal_part_3", "metal_part_4", "metal_part_5"})
      cell.p.detector.send(core::ObjectCreated{o, "metal_part", false, {}});
    cell.rt.run_until_idle();
    cell.move("metal_part_1", PointWorld::kWelding);
    cell.move("metal_part_2", PointWorld::kWelding);
    ASSERT_EQ(cell.out->of<Task>().size(), 1U);
    EXPECT_EQ(cell.out->of<Task>()[0].objects,
              (std::vector<std::string>{"metal_part_1", "metal_part_2"}));
    // The pair is in task 1 (say it waits for the operator): the third part is not alone at the
    // welding location, and has no partner there.
    cell.move("metal_part_3", PointWorld::kWelding);
    ASSERT_EQ(cell.out->of<Task>().size(), 2U) << "seed " << seed;
    EXPECT_EQ(cell.out->of<Task>()[1].action, "Move_Metal_Part");
    EXPECT_EQ(cell.out->of<Task>()[1].objects, std::vector<std::string>{"metal_part_3"});
    // Its move is done: the fourth part welds with it, and only with it.
    cell.p.manager.send(TaskEnded{cell.out->of<Task>()[1].seq});
    cell.rt.run_until_idle();
    cell.move("metal_part_4", PointWorld::kWelding);
    ASSERT_EQ(cell.out->of<Task>().size(), 3U);
    EXPECT_EQ(cell.out->of<Task>()[2].action, "Weld_Metal_Part");
    EXPECT_EQ(cell.out->of<Task>()[2].objects,
              (std::vector<std::string>{"metal_part_3", "metal_part_4"}));
    // The first weld is cancelled: its parts are free again; a fifth part pairs with one of them.
    cell.p.manager.send(TaskEnded{cell.out->of<Task>()[0].seq});
    cell.rt.run_until_idle();
    cell.move("metal_part_5", PointWorld::kWelding);
    ASSERT_EQ(cell.out->of<Task>().size(), 4U);
    EXPECT_EQ(cell.out->of<Task>()[3].action, "Weld_Metal_Part");
    ASSERT_EQ(cell.out->of<Task>()[3].objects.size(), 2U);
    EXPECT_EQ(cell.out->of<Task>()[3].objects[1], "metal_part_5");
    EXPECT_NE(cell.out->of<Task>()[3].objects[0], "metal_part_3");
    EXPECT_NE(cell.out->of<Task>()[3].objects[0], "metal_part_4");
    EXPECT_TRUE(cell.out->of<Rejected>().empty());
  }
}

TEST(DeductionPipelineTest, PartReleasedElsewhereInTheWorkspaceIsAMove) {
  Cell cell(3);
  cell.move("metal_part_1", PointWorld::kWelding);
  cell.move("metal_part_2", Eigen::Vector3d{0.5, 0.5, 0.0});
  ASSERT_EQ(cell.out->of<Task>().size(), 1U);
  EXPECT_EQ(cell.out->of<Task>()[0].action, "Move_Metal_Part");
  EXPECT_EQ(cell.out->of<Task>()[0].objects, std::vector<std::string>{"metal_part_2"});
}

TEST(DeductionPipelineTest, ReleaseOutsideEveryWorkspaceDeducesNothingAndCanBeRetried) {
  Cell cell(4);
  cell.move("metal_part_1", kOutside);  // Undefined Position
  EXPECT_TRUE(cell.out->of<Task>().empty());
  EXPECT_TRUE(cell.out->of<Rejected>().empty());
  cell.move("metal_part_1", kPallet);  // from Undefined Position, grasp again: a move
  ASSERT_EQ(cell.out->of<Task>().size(), 1U);
  EXPECT_EQ(cell.out->of<Task>()[0].action, "Move_Metal_Part");
}

TEST(DeductionPipelineTest, InvalidSequencesAreRejectedWithAReasonAndNothingElseIsLost) {
  Cell cell(5);
  cell.event(Kind::kRelease, "metal_part_1", kPallet);         // not held
  cell.event(Kind::kSelect, "metal_part_1");                   // ok
  cell.event(Kind::kSelect, "metal_part_1", {}, "op2");        // held by op1
  cell.event(Kind::kRelease, "metal_part_1", kPallet, "op2");  // held by op1
  cell.event(Kind::kDrag, "metal_part_2", kPallet);            // not held
  cell.event(Kind::kSelect, "no_such_part");                   // unknown
  cell.event(Kind::kRelease, "metal_part_1", kPallet);         // ok: a move
  ASSERT_EQ(cell.out->of<Rejected>().size(), 5U);
  EXPECT_EQ(cell.out->of<Rejected>()[0].reason, "RELEASE of an object that is not held");
  EXPECT_EQ(cell.out->of<Rejected>()[1].reason,
            "GRASP while the object is already held by operator op1");
  EXPECT_EQ(cell.out->of<Rejected>()[2].reason, "RELEASE of an object held by operator op1");
  EXPECT_EQ(cell.out->of<Rejected>()[3].reason, "drag of an object that is not held");
  EXPECT_EQ(cell.out->of<Rejected>()[4].reason, "unknown object");
  EXPECT_EQ(cell.out->of<Rejected>()[4].event_seq, 6U);
  ASSERT_EQ(cell.out->of<Task>().size(), 1U);  // the valid grasp/release still deduced its move
  EXPECT_EQ(cell.out->of<Task>()[0].event_seq, 7U);
}

TEST(DeductionPipelineTest, ObjectWithoutATaskNetIsRejectedAtTheManager) {
  Cell cell(6);
  cell.move("obstacle", kPallet);  // kind "obstacle" has no task net
  EXPECT_TRUE(cell.out->of<Task>().empty());
  ASSERT_EQ(cell.out->of<Rejected>().size(), 2U);  // its GRASP and its RELEASE
  EXPECT_EQ(cell.out->of<Rejected>()[0].reason, "no task net for this object's kind");
}

TEST(DeductionPipelineTest, ManyOperatorsAndObjectsLoseNothing) {
  // 8 operators each move their own 10 parts back and forth; every release inside the workspace
  // is a move, and every event arrives: deduced moves = releases.
  actors::DeterministicRuntime rt(11);
  auto world = std::make_shared<PointWorld>();
  auto [collector, out] = testing::collect<Task, Rejected>(rt);
  auto p = spawn_deduction(rt, metal_part_db(), world, collector, collector);
  std::uint64_t seq = 0;
  for (int op = 0; op < 8; ++op) {
    for (int k = 0; k < 10; ++k) {
      p.detector.send(
          core::ObjectCreated{fmt::format("part_{}_{}", op, k), "metal_part", false, {}});
    }
  }
  for (int round = 0; round < 5; ++round) {
    for (int op = 0; op < 8; ++op) {
      for (int k = 0; k < 10; ++k) {
        const auto obj = fmt::format("part_{}_{}", op, k);
        const auto o = fmt::format("op{}", op);
        p.detector.send(PhysicalEvent{++seq, 0, o, Kind::kSelect, obj, {}});
        p.detector.send(PhysicalEvent{++seq, 0, o, Kind::kRelease, obj, kPallet});
      }
    }
  }
  rt.run_until_idle();
  EXPECT_TRUE(out->of<Rejected>().empty());
  EXPECT_EQ(out->of<Task>().size(), 8U * 10U * 5U);
}

// How many events a stage gathers before passing them on (kMaxStageBatch) changes when tasks come
// out, never which or in what order: a burst of 8 operators' selects, releases and invalid
// events gives the same tasks and rejections batched by 1, 7, 32 or until drained. With a cap,
// the first task comes out while the detector still has most of the burst before it.
class FirstTaskProbe : public actors::Actor<std::variant<Task, Rejected>> {
 public:
  FirstTaskProbe(std::shared_ptr<Inbox> inbox, std::shared_ptr<std::uint64_t> received_then,
                 std::shared_ptr<std::shared_ptr<const UserActionDetectorActor::State>> detector)
      : inbox_(std::move(inbox)),
        received_then_(std::move(received_then)),
        detector_(std::move(detector)) {}
  void on(Task t) {
    if (inbox_->of<Task>().empty()) *received_then_ = (*detector_)->received.load();
    inbox_->of<Task>().push_back(std::move(t));
  }
  void on(Rejected r) { inbox_->of<Rejected>().push_back(std::move(r)); }

 private:
  std::shared_ptr<Inbox> inbox_;
  std::shared_ptr<std::uint64_t> received_then_;
  std::shared_ptr<std::shared_ptr<const UserActionDetectorActor::State>> detector_;
};

struct BurstOutcome {
  std::vector<std::string> tasks, rejections;
  std::uint64_t events = 0, received_at_first_task = 0;
};

BurstOutcome burst(std::size_t max_batch) {
  actors::DeterministicRuntime rt(13);
  auto world = std::make_shared<PointWorld>();
  auto inbox = std::make_shared<Inbox>();
  auto received_then = std::make_shared<std::uint64_t>(0);
  auto detector = std::make_shared<std::shared_ptr<const UserActionDetectorActor::State>>();
  auto probe = rt.spawn<FirstTaskProbe>({.name = "probe"}, inbox, received_then, detector);
  auto p = spawn_deduction(rt, metal_part_db(), world, probe, probe, 0, 0, {}, max_batch);
  *detector = p.detector_state;
  for (int op = 0; op < 8; ++op) {
    for (int k = 0; k < 10; ++k) {
      p.detector.send(
          core::ObjectCreated{fmt::format("part_{}_{}", op, k), "metal_part", false, {}});
    }
  }
  rt.run_until_idle();
  BurstOutcome o;
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < 10; ++k) {
      for (int op = 0; op < 8; ++op) {
        const auto obj = fmt::format("part_{}_{}", op, k);
        const auto who = fmt::format("op{}", op);
        p.detector.send(PhysicalEvent{++o.events, 0, who, Kind::kSelect, obj, {}});
        // Every third part is released twice: the second is rejected.
        p.detector.send(PhysicalEvent{++o.events, 0, who, Kind::kRelease, obj, kPallet});
        if (k % 3 == 0)
          p.detector.send(PhysicalEvent{++o.events, 0, who, Kind::kRelease, obj, kPallet});
      }
    }
  }
  rt.run_until_idle();
  for (const auto& t : inbox->of<Task>()) {
    o.tasks.push_back(fmt::format("{} {} {}", t.event_seq, t.action, fmt::join(t.objects, ",")));
  }
  for (const auto& r : inbox->of<Rejected>())
    o.rejections.push_back(fmt::format("{} {}", r.event_seq, r.reason));
  o.received_at_first_task = *received_then;
  return o;
}

TEST(DeductionPipelineTest, HowManyEventsAStagePassesOnAtOnceChangesWhenNotWhat) {
  const auto drained = burst(0);
  ASSERT_EQ(drained.tasks.size(), 8U * 10U * 3U);
  ASSERT_EQ(drained.rejections.size(), 8U * 4U * 3U);
  for (const std::size_t cap : {std::size_t{1}, std::size_t{7}, kMaxStageBatch}) {
    const auto capped = burst(cap);
    EXPECT_EQ(capped.tasks, drained.tasks) << "batches of " << cap;
    EXPECT_EQ(capped.rejections, drained.rejections) << "batches of " << cap;
  }
  // Until drained, the detector takes the whole burst before anything is passed on.
  EXPECT_EQ(drained.received_at_first_task, drained.events);
  EXPECT_LT(burst(kMaxStageBatch).received_at_first_task, drained.events / 2);
}

// Admission control: at most the limit of events is in the pipeline; more are refused at the
// door (counted), every admitted one is handled or rejected and gives its place back, and the
// balance taken = drags + traced + rejected holds.
TEST(DeductionPipelineTest, AdmissionBoundsTheEventsInFlightAndLosesNoAdmittedOne) {
  actors::DeterministicRuntime rt(12);
  auto world = std::make_shared<PointWorld>();
  auto [collector, out] = testing::collect<Task, Rejected>(rt);
  auto p = spawn_deduction(rt, metal_part_db(), world, collector, collector, 0, 16);
  for (int k = 0; k < 50; ++k)
    p.detector.send(core::ObjectCreated{fmt::format("part_{}", k), "metal_part", false, {}});
  rt.run_until_idle();
  std::uint64_t seq = 0, taken = 0, refused = 0;
  auto offer = [&](Kind kind, const std::string& obj, const Eigen::Vector3d& at) {
    PhysicalEvent e{++seq, 0, "op1", kind, obj, at, Eigen::Quaterniond::Identity(), true};
    if (!p.admission->try_enter()) {
      ++refused;
      return;
    }
    ASSERT_EQ(p.detector.send(std::move(e)), actors::SendStatus::kOk);
    ++taken;
  };
  // A flood of 150 events while the runtime does not run: 16 go in, the rest are refused.
  for (int k = 0; k < 50; ++k) {
    const auto obj = fmt::format("part_{}", k);
    offer(Kind::kSelect, obj, {});
    offer(Kind::kDrag, obj, kPallet);
    offer(Kind::kRelease, obj, kPallet);
  }
  EXPECT_EQ(taken, 16u);
  EXPECT_EQ(refused, 134u);
  EXPECT_EQ(p.admission->refused(), 134u);
  EXPECT_EQ(p.admission->in_flight(), 16u);
  rt.run_until_idle();
  EXPECT_EQ(p.admission->in_flight(), 0u);  // every admitted event gave its place back
  auto a = p.accounting();
  EXPECT_EQ(a.received, taken);
  EXPECT_EQ(a.drags + a.traced + out->of<Rejected>().size(), taken);
  // 16 events: parts 0-4 moved (15 events), part 5 selected: 5 moves deduced.
  EXPECT_EQ(out->of<Task>().size(), 5u);
  EXPECT_TRUE(out->of<Rejected>().empty());
  // Room again: the next events are admitted; events seen by the runtime in between leave too.
  for (int k = 0; k < 20; ++k) {
    offer(Kind::kRelease, "part_5",
          kPallet);  // the first ends part 5's move; the rest are rejected
    rt.run_until_idle();
  }
  EXPECT_EQ(taken, 36u);
  EXPECT_EQ(p.admission->in_flight(), 0u);
  a = p.accounting();
  EXPECT_EQ(out->of<Task>().size(), 6u);
  EXPECT_EQ(out->of<Rejected>().size(), 19u);
  EXPECT_EQ(a.drags + a.traced + out->of<Rejected>().size(), taken);
}

// The release that completes the weld, as the pipeline's message trace: one delivery per stage,
// the task to the session's stand-in, and the task manager's demand for the next batch, which
// the seed may deliver before, between or after the last two; then nothing.
TEST(DeductionPipelineTest, TheReleaseThatMakesTheWeldIsThisTrace) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    testing::TraceFixture f(seed);
    auto world = std::make_shared<PointWorld>();
    auto sink = f.collect<Task, Rejected>("session");
    auto p = spawn_deduction(f.rt, metal_part_db(), world, sink.address, sink.address);
    for (const char* o : {"metal_part_1", "metal_part_2"})
      f.inject(p.detector, core::ObjectCreated{o, "metal_part", false, {}});
    std::uint64_t seq = 0;
    const auto send = [&](Kind k, const std::string& o) {
      if (k != Kind::kSelect) world->wireframes[o] = PointWorld::kWelding;
      f.inject(p.detector, PhysicalEvent{++seq, 1.0 * static_cast<double>(seq), "op1", k, o,
                                         PointWorld::kWelding});
    };
    for (const auto k : {Kind::kSelect, Kind::kDrag, Kind::kRelease}) send(k, "metal_part_1");
    send(Kind::kSelect, "metal_part_2");
    send(Kind::kDrag, "metal_part_2");
    f.forget();
    send(Kind::kRelease, "metal_part_2");
    EXPECT_TRUE(f.expect("test -> user_action_detector: PhysicalEvent")) << "seed " << seed;
    EXPECT_TRUE(f.expect("user_action_detector -> messenger: Put")) << "seed " << seed;
    EXPECT_TRUE(f.expect("messenger -> task_manager: Batch")) << "seed " << seed;
    // The manager sends the batch on and demands the next one at once: the demand may be
    // delivered before, between or after the interpretation and its task.
    EXPECT_TRUE(f.expect_unordered({"task_manager -> task_interpreter: InterpretBatch",
                                    "task_interpreter -> session: TaskDescription",
                                    "task_manager -> messenger: Demand"}))
        << "seed " << seed;
    EXPECT_TRUE(f.expect_quiet()) << "seed " << seed;
    ASSERT_EQ(sink.inbox->of<Task>().size(), 1u);
    EXPECT_EQ(sink.inbox->of<Task>()[0].action, "Weld_Metal_Part");
    EXPECT_TRUE(sink.inbox->of<Rejected>().empty());
  }
}

}  // namespace
}  // namespace mrs::deduction
