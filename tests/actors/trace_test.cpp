#include "mrs/actors/trace.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "mrs/actors/deterministic_runtime.hpp"
#include "test_actors.hpp"

namespace mrs::actors::testing {
namespace {

using namespace std::chrono_literals;

TEST(TraceTest, HookSeesEveryDeliveryWithSenderReceiverAndType) {
  std::vector<TraceEvent> events;  // outlives the runtime, whose shutdown is traced too
  DeterministicRuntime rt(1);
  rt.set_trace_hook([&](const TraceEvent& e) { events.push_back(e); });
  auto counter = rt.spawn<Counter>({});
  auto out = std::make_shared<AskOutcome>();
  auto asker =
      rt.spawn<Asker<CounterProtocol, GetCount>>({}, counter, GetCount{}, Duration{1s}, out);
  rt.run_until_idle();
  ASSERT_TRUE(out->ok);
  // start x2, the request, the reply.
  ASSERT_EQ(events.size(), 4U);
  const auto request = std::find_if(events.begin(), events.end(), [](const TraceEvent& e) {
    return e.type == "mrs::actors::testing::GetCount";
  });
  ASSERT_NE(request, events.end());
  EXPECT_EQ(request->sender, asker.id());
  EXPECT_EQ(request->receiver, counter.id());
  EXPECT_FALSE(request->system);
  const auto reply = std::find_if(events.begin(), events.end(),
                                  [](const TraceEvent& e) { return e.type == "sys:reply"; });
  ASSERT_NE(reply, events.end());
  EXPECT_EQ(reply->sender, counter.id());
  EXPECT_EQ(reply->receiver, asker.id());
}

TEST(TraceTest, ChromeTraceIsValidJsonWithOneTrackPerActor) {
  ChromeTraceRecorder recorder;
  DeterministicRuntime rt(1);
  rt.set_trace_hook(recorder.hook());
  auto counter = rt.spawn<Counter>({.name = "counter"});
  for (int i = 0; i < 3; ++i) counter.send(Increment{});
  rt.run_until_idle();
  std::ostringstream out;
  recorder.write(out, rt.metrics());
  const auto json = nlohmann::json::parse(out.str());
  int slices = 0;
  bool named = false;
  for (const auto& e : json.at("traceEvents")) {
    if (e.at("ph") == "X") {
      ++slices;
      EXPECT_EQ(e.at("tid"), counter.id().value());
    }
    if (e.at("ph") == "M" && e.at("name") == "thread_name") {
      named = named || e.at("args").at("name") == "counter";
    }
  }
  EXPECT_EQ(slices, 4);  // start + 3 increments
  EXPECT_TRUE(named);
}

TEST(TraceTest, DigestDependsOnOrder) {
  TraceDigest a;
  TraceDigest b;
  const TraceEvent x{Duration{0}, Duration{0}, ActorId{1}, ActorId{2}, "X", false};
  const TraceEvent y{Duration{0}, Duration{0}, ActorId{2}, ActorId{1}, "Y", false};
  a.add(x);
  a.add(y);
  b.add(y);
  b.add(x);
  EXPECT_NE(a.value(), b.value());
  EXPECT_EQ(digest_hex(0xabcU), "0x0000000000000abc");
}

}  // namespace
}  // namespace mrs::actors::testing
