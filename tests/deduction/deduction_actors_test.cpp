// The deduction pipeline (detector -> messenger -> manager -> interpreter) on the deterministic
// runtime, replaying the thesis's case study and invalid operator sequences under many seeds.

#include "mrs/deduction/deduction_actors.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <map>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace mrs::deduction {
namespace {

using core::PhysicalEvent;
using Kind = core::PhysicalEvent::Kind;

// A workcell seen through the world-query interface: one welding location (a 10 cm sphere at
// x = 1), a pallet at x = -1, every robot's workspace |x| < 2; wireframes where the test puts them.
class FakeWorld final : public core::EmptyWorld {
 public:
  std::map<std::string, Eigen::Vector3d> wireframes;

  bool inside_any_workspace(const Eigen::Vector3d& p) const override {
    return std::abs(p.x()) < 2.0;
  }
  std::optional<std::string> welding_location_at(const Eigen::Vector3d& p) const override {
    if ((p - kWelding).norm() < 0.1) return "welding";
    return std::nullopt;
  }
  std::vector<std::string> wireframes_at(const std::string& name) const override {
    std::vector<std::string> out;
    for (const auto& [o, p] : wireframes) {
      if (name == "welding" && (p - kWelding).norm() < 0.1) out.push_back(o);
    }
    return out;
  }
  static inline const Eigen::Vector3d kWelding{1.0, 0.0, 0.0};
};

const Eigen::Vector3d kPallet{-1.0, 0.0, 0.0};
const Eigen::Vector3d kOutside{5.0, 0.0, 0.0};

struct Collected {
  std::vector<core::TaskDescription> tasks;
  std::vector<core::RejectedEvent> rejected;
};
using CollectorProtocol = std::variant<core::TaskDescription, core::RejectedEvent>;
class Collector : public actors::Actor<CollectorProtocol> {
 public:
  explicit Collector(std::shared_ptr<Collected> out) : out_(std::move(out)) {}
  void on(core::TaskDescription t) { out_->tasks.push_back(std::move(t)); }
  void on(core::RejectedEvent r) { out_->rejected.push_back(std::move(r)); }

 private:
  std::shared_ptr<Collected> out_;
};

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
  explicit Cell(std::uint64_t seed) : rt(seed), world(std::make_shared<FakeWorld>()) {
    out = std::make_shared<Collected>();
    auto collector = rt.spawn<Collector>({.name = "collector"}, out);
    p = spawn_deduction(rt, metal_part_db(), world, collector, collector);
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
  std::shared_ptr<FakeWorld> world;
  std::shared_ptr<Collected> out;
  DeductionPipeline p;
  std::uint64_t seq = 0;
};

TEST(DeductionPipelineTest, CaseStudyDeducesWeldThenMoveOfTheComposite) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Cell cell(seed);
    cell.move("metal_part_1", FakeWorld::kWelding);  // 5.3: one part there, no action
    EXPECT_TRUE(cell.out->tasks.empty());
    cell.move("metal_part_2", FakeWorld::kWelding);  // 5.3: the second part: weld
    ASSERT_EQ(cell.out->tasks.size(), 1U) << "seed " << seed;
    const auto& weld = cell.out->tasks[0];
    EXPECT_EQ(weld.action, "Weld_Metal_Part");
    EXPECT_EQ(weld.objects, (std::vector<std::string>{"metal_part_1", "metal_part_2"}));
    EXPECT_EQ(weld.seq, 1U);
    // The weld makes a composite, which starts in Welding Position (thesis 5.4).
    cell.world->wireframes.erase("metal_part_1");
    cell.world->wireframes.erase("metal_part_2");
    cell.p.detector.send(
        core::ObjectCreated{"composite_1", "composite", true, {"metal_part_1", "metal_part_2"}});
    cell.move("composite_1", kPallet);
    ASSERT_EQ(cell.out->tasks.size(), 2U);
    EXPECT_EQ(cell.out->tasks[1].action, "Move_Metal_Part");
    EXPECT_EQ(cell.out->tasks[1].objects, std::vector<std::string>{"composite_1"});
    ASSERT_TRUE(cell.out->tasks[1].goal);
    EXPECT_TRUE(cell.out->tasks[1].goal->isApprox(kPallet));
    EXPECT_TRUE(cell.out->rejected.empty());
    // The parts are gone: moving one is an unknown object now, and the reason names the
    // composite to drag.
    cell.event(Kind::kSelect, "metal_part_1");
    ASSERT_EQ(cell.out->rejected.size(), 1U);
    EXPECT_EQ(cell.out->rejected[0].reason,
              "unknown object: metal_part_1 is now part of composite_1; drag composite_1 to move "
              "it");
    cell.event(Kind::kSelect, "no_such_part");
    ASSERT_EQ(cell.out->rejected.size(), 2U);
    EXPECT_EQ(cell.out->rejected[1].reason, "unknown object");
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
    cell.move("metal_part_1", FakeWorld::kWelding);
    cell.move("metal_part_2", FakeWorld::kWelding);
    ASSERT_EQ(cell.out->tasks.size(), 1U);
    EXPECT_EQ(cell.out->tasks[0].objects,
              (std::vector<std::string>{"metal_part_1", "metal_part_2"}));
    // The pair is in task 1 (say it waits for the operator): the third part is not alone at the
    // welding location, and has no partner there.
    cell.move("metal_part_3", FakeWorld::kWelding);
    ASSERT_EQ(cell.out->tasks.size(), 2U) << "seed " << seed;
    EXPECT_EQ(cell.out->tasks[1].action, "Move_Metal_Part");
    EXPECT_EQ(cell.out->tasks[1].objects, std::vector<std::string>{"metal_part_3"});
    // Its move is done: the fourth part welds with it, and only with it.
    cell.p.manager.send(TaskEnded{cell.out->tasks[1].seq});
    cell.rt.run_until_idle();
    cell.move("metal_part_4", FakeWorld::kWelding);
    ASSERT_EQ(cell.out->tasks.size(), 3U);
    EXPECT_EQ(cell.out->tasks[2].action, "Weld_Metal_Part");
    EXPECT_EQ(cell.out->tasks[2].objects,
              (std::vector<std::string>{"metal_part_3", "metal_part_4"}));
    // The first weld is cancelled: its parts are free again; a fifth part pairs with one of them.
    cell.p.manager.send(TaskEnded{cell.out->tasks[0].seq});
    cell.rt.run_until_idle();
    cell.move("metal_part_5", FakeWorld::kWelding);
    ASSERT_EQ(cell.out->tasks.size(), 4U);
    EXPECT_EQ(cell.out->tasks[3].action, "Weld_Metal_Part");
    ASSERT_EQ(cell.out->tasks[3].objects.size(), 2U);
    EXPECT_EQ(cell.out->tasks[3].objects[1], "metal_part_5");
    EXPECT_NE(cell.out->tasks[3].objects[0], "metal_part_3");
    EXPECT_NE(cell.out->tasks[3].objects[0], "metal_part_4");
    EXPECT_TRUE(cell.out->rejected.empty());
  }
}

TEST(DeductionPipelineTest, PartReleasedElsewhereInTheWorkspaceIsAMove) {
  Cell cell(3);
  cell.move("metal_part_1", FakeWorld::kWelding);
  cell.move("metal_part_2", Eigen::Vector3d{0.5, 0.5, 0.0});
  ASSERT_EQ(cell.out->tasks.size(), 1U);
  EXPECT_EQ(cell.out->tasks[0].action, "Move_Metal_Part");
  EXPECT_EQ(cell.out->tasks[0].objects, std::vector<std::string>{"metal_part_2"});
}

TEST(DeductionPipelineTest, ReleaseOutsideEveryWorkspaceDeducesNothingAndCanBeRetried) {
  Cell cell(4);
  cell.move("metal_part_1", kOutside);  // Undefined Position
  EXPECT_TRUE(cell.out->tasks.empty());
  EXPECT_TRUE(cell.out->rejected.empty());
  cell.move("metal_part_1", kPallet);  // from Undefined Position, grasp again: a move
  ASSERT_EQ(cell.out->tasks.size(), 1U);
  EXPECT_EQ(cell.out->tasks[0].action, "Move_Metal_Part");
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
  ASSERT_EQ(cell.out->rejected.size(), 5U);
  EXPECT_EQ(cell.out->rejected[0].reason, "RELEASE of an object that is not held");
  EXPECT_EQ(cell.out->rejected[1].reason, "GRASP while the object is already held by operator op1");
  EXPECT_EQ(cell.out->rejected[2].reason, "RELEASE of an object held by operator op1");
  EXPECT_EQ(cell.out->rejected[3].reason, "drag of an object that is not held");
  EXPECT_EQ(cell.out->rejected[4].reason, "unknown object");
  EXPECT_EQ(cell.out->rejected[4].event_seq, 6U);
  ASSERT_EQ(cell.out->tasks.size(), 1U);  // the valid grasp/release still deduced its move
  EXPECT_EQ(cell.out->tasks[0].event_seq, 7U);
}

TEST(DeductionPipelineTest, ObjectWithoutATaskNetIsRejectedAtTheManager) {
  Cell cell(6);
  cell.move("obstacle", kPallet);  // kind "obstacle" has no task net
  EXPECT_TRUE(cell.out->tasks.empty());
  ASSERT_EQ(cell.out->rejected.size(), 2U);  // its GRASP and its RELEASE
  EXPECT_EQ(cell.out->rejected[0].reason, "no task net for this object's kind");
}

TEST(DeductionPipelineTest, ManyOperatorsAndObjectsLoseNothing) {
  // 8 operators each move their own 10 parts back and forth; every release inside the workspace
  // is a move, and every event arrives: deduced moves = releases.
  actors::DeterministicRuntime rt(11);
  auto world = std::make_shared<FakeWorld>();
  auto out = std::make_shared<Collected>();
  auto collector = rt.spawn<Collector>({}, out);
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
  EXPECT_TRUE(out->rejected.empty());
  EXPECT_EQ(out->tasks.size(), 8U * 10U * 5U);
}

// Admission control: at most the limit of events is in the pipeline; more are refused at the
// door (counted), every admitted one is handled or rejected and gives its place back, and the
// balance taken = drags + traced + rejected holds.
TEST(DeductionPipelineTest, AdmissionBoundsTheEventsInFlightAndLosesNoAdmittedOne) {
  actors::DeterministicRuntime rt(12);
  auto world = std::make_shared<FakeWorld>();
  auto out = std::make_shared<Collected>();
  auto collector = rt.spawn<Collector>({}, out);
  auto p = spawn_deduction(rt, metal_part_db(), world, collector, collector, 0, 16);
  for (int k = 0; k < 50; ++k)
    p.detector.send(core::ObjectCreated{fmt::format("part_{}", k), "metal_part", false, {}});
  rt.run_until_idle();
  std::uint64_t seq = 0, taken = 0, refused = 0;
  auto offer = [&](Kind kind, const std::string& obj, const Eigen::Vector3d& at) {
    PhysicalEvent e{++seq, 0, "op1", kind, obj, at, true};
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
  EXPECT_EQ(a.drags + a.traced + out->rejected.size(), taken);
  // 16 events: parts 0-4 moved (15 events), part 5 selected: 5 moves deduced.
  EXPECT_EQ(out->tasks.size(), 5u);
  EXPECT_TRUE(out->rejected.empty());
  // Room again: the next events are admitted; events seen by the runtime in between leave too.
  for (int k = 0; k < 20; ++k) {
    offer(Kind::kRelease, "part_5",
          kPallet);  // the first ends part 5's move; the rest are rejected
    rt.run_until_idle();
  }
  EXPECT_EQ(taken, 36u);
  EXPECT_EQ(p.admission->in_flight(), 0u);
  a = p.accounting();
  EXPECT_EQ(out->tasks.size(), 6u);
  EXPECT_EQ(out->rejected.size(), 19u);
  EXPECT_EQ(a.drags + a.traced + out->rejected.size(), taken);
}

}  // namespace
}  // namespace mrs::deduction
