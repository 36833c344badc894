#include <gtest/gtest.h>

#include "mrs/actors/deterministic_runtime.hpp"
#include "test_actors.hpp"

namespace mrs::actors::testing {
namespace {

using namespace std::chrono_literals;

TEST(MailboxTest, UnboundedByDefaultWithHighWaterMark) {
  DeterministicRuntime rt(1);
  auto counter = rt.spawn<Counter>({});
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(counter.send(Increment{}), SendStatus::kOk);
  EXPECT_EQ(counter.ref().metrics().mailbox_size, 1000U);
  rt.run_until_idle();
  const auto m = counter.ref().metrics();
  EXPECT_EQ(m.handled, 1000U);
  EXPECT_EQ(m.mailbox_size, 0U);
  EXPECT_EQ(m.mailbox_high_water, 1000U);
}

TEST(MailboxTest, BoundedRejectRefusesAndCounts) {
  DeterministicRuntime rt(1);
  auto counter =
      rt.spawn<Counter>({.mailbox = {.capacity = 2, .overflow = OverflowPolicy::kReject}});
  EXPECT_EQ(counter.send(Increment{}), SendStatus::kOk);
  EXPECT_EQ(counter.send(Increment{}), SendStatus::kOk);
  EXPECT_EQ(counter.send(Increment{}), SendStatus::kMailboxFull);
  const auto m = counter.ref().metrics();
  EXPECT_EQ(m.rejected_full, 1U);
  EXPECT_EQ(m.mailbox_size, 2U);
}

// Fills the counter's mailbox and asks it, all within one handler, so the counter cannot handle
// anything in between: `ask_first` asks before filling instead.
struct Go {};
using FillerProtocol = std::variant<Go>;
class FillAndAsk : public Actor<FillerProtocol> {
 public:
  FillAndAsk(Address<CounterProtocol> counter, bool ask_first, std::shared_ptr<AskOutcome> out)
      : counter_(std::move(counter)), ask_first_(ask_first), out_(std::move(out)) {}
  void on(Go) {
    if (ask_first_) ask();
    for (int i = 0; i < 5; ++i) (void)counter_.send(Increment{});
    if (!ask_first_) ask();
  }

 private:
  void ask() {
    request(counter_, GetCount{}, Duration{1s}, [out = out_](Reply<int> r) {
      out->done = true;
      out->ok = r.has_value();
      if (!r) out->error = r.error().code;
    });
  }
  Address<CounterProtocol> counter_;
  bool ask_first_;
  std::shared_ptr<AskOutcome> out_;
};

TEST(MailboxTest, RequestToAFullMailboxGetsAnErrorReplyAtOnce) {
  DeterministicRuntime rt(1);
  auto counter =
      rt.spawn<Counter>({.mailbox = {.capacity = 2, .overflow = OverflowPolicy::kReject}});
  auto out = std::make_shared<AskOutcome>();
  auto filler = rt.spawn<FillAndAsk>({}, counter, false, out);
  filler.send(Go{});
  rt.run_until_idle();
  ASSERT_TRUE(out->done);
  EXPECT_FALSE(out->ok);
  EXPECT_EQ(out->error, ErrorCode::kMailboxFull);
  EXPECT_EQ(counter.ref().metrics().rejected_full, 4U);  // 3 increments and the request
  EXPECT_EQ(rt.now(), Duration{0});
}

TEST(MailboxTest, DropOldestKeepsTheNewest) {
  DeterministicRuntime rt(1);
  auto log = std::make_shared<std::vector<Note>>();
  auto rec = rt.spawn<Recorder>(
      {.mailbox = {.capacity = 2, .overflow = OverflowPolicy::kDropOldest}}, log);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(rec.send(Note{0, i}), SendStatus::kOk);
  rt.run_until_idle();
  ASSERT_EQ(log->size(), 2U);
  EXPECT_EQ((*log)[0].value, 3);
  EXPECT_EQ((*log)[1].value, 4);
  EXPECT_EQ(rec.ref().metrics().dropped_oldest, 3U);
}

TEST(MailboxTest, DroppedRequestGetsAnErrorNotATimeout) {
  DeterministicRuntime rt(2);
  auto counter =
      rt.spawn<Counter>({.mailbox = {.capacity = 2, .overflow = OverflowPolicy::kDropOldest}});
  auto out = std::make_shared<AskOutcome>();
  auto filler = rt.spawn<FillAndAsk>({}, counter, true, out);
  filler.send(Go{});
  rt.run_until_idle();
  ASSERT_TRUE(out->done);
  EXPECT_FALSE(out->ok);
  EXPECT_EQ(out->error, ErrorCode::kDropped);
  EXPECT_EQ(counter.ref().metrics().dropped_oldest, 4U);
  EXPECT_EQ(rt.now(), Duration{0});
}

// System messages bypass the bound: an actor whose mailbox is full still gets its replies.
using ProxyProtocol = std::variant<Go, Increment>;
class Proxy : public Actor<ProxyProtocol> {
 public:
  Proxy(Address<CounterProtocol> counter, std::shared_ptr<AskOutcome> out)
      : counter_(std::move(counter)), out_(std::move(out)) {}
  void on(Go) {
    request(counter_, GetCount{}, Duration{1s}, [out = out_](Reply<int> r) {
      out->done = true;
      out->ok = r.has_value();
    });
    // Fill our own mailbox to its bound before the reply comes back.
    while (self().send(Increment{}) == SendStatus::kOk) {
    }
  }
  void on(Increment) {}

 private:
  Address<CounterProtocol> counter_;
  std::shared_ptr<AskOutcome> out_;
};

TEST(MailboxTest, SystemMessagesAreNeverDroppedByTheBound) {
  DeterministicRuntime rt(3);
  auto counter = rt.spawn<Counter>({});
  auto out = std::make_shared<AskOutcome>();
  auto proxy = rt.spawn<Proxy>({.mailbox = {.capacity = 3, .overflow = OverflowPolicy::kReject}},
                               counter, out);
  proxy.send(Go{});
  rt.run_until_idle();
  ASSERT_TRUE(out->done);
  EXPECT_TRUE(out->ok);
  EXPECT_GE(proxy.ref().metrics().rejected_full, 1U);
}

TEST(MailboxTest, MetricsCountHandlerTimeAndMessages) {
  DeterministicRuntime rt(4);
  auto counter = rt.spawn<Counter>({.name = "c"});
  for (int i = 0; i < 10; ++i) counter.send(Increment{});
  rt.run_until_idle();
  const auto all = rt.metrics();
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].name, "c");
  EXPECT_EQ(all[0].handled, 10U);
  EXPECT_GE(all[0].system_handled, 1U);  // its start
  EXPECT_GE(all[0].handler_time.count(), 0);
}

}  // namespace
}  // namespace mrs::actors::testing
