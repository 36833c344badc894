// The operator protocol's parser on its own (docs/operator-protocol.md): every message type,
// and the reasons a message is refused.

#include "mrs/session/protocol.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "mrs/session/jsonl.hpp"

namespace mrs::session {
namespace {

using K = core::OperatorCommand::Kind;

OperatorMessage ok(const std::string& text) {
  auto m = parse_message(text, "operator_1");
  EXPECT_TRUE(m) << text << ": " << (m ? "" : m.error().message);
  return m ? std::move(*m) : OperatorMessage{StateQuery{}};
}

std::string refused(const std::string& text) {
  auto m = parse_message(text, "operator_1");
  EXPECT_FALSE(m) << text;
  return m ? "" : m.error().message;
}

TEST(ProtocolTest, EveryMessageTypeBecomesItsValue) {
  auto h = std::get<Hello>(ok(R"({"type":"hello","v":1,"operator":"op_2","approval":true})"));
  EXPECT_EQ(h.operator_id, "op_2");
  EXPECT_EQ(h.approval, std::optional<bool>(true));

  auto d = std::get<OperatorEvent>(
      ok(R"({"type":"drag","object":"p","to":"welding_location","offset_m":[0.1,0,0],"ref":7})"));
  EXPECT_EQ(d.event.kind, core::PhysicalEvent::Kind::kDrag);
  EXPECT_EQ(d.event.location, "welding_location");
  EXPECT_DOUBLE_EQ(d.event.offset_m.x(), 0.1);
  EXPECT_EQ(d.event.operator_id, "operator_1");  // the connection's
  EXPECT_EQ(d.ref, "7");
  EXPECT_LT(d.event.time_s, 0);  // now

  EXPECT_FALSE(d.event.yaw_rad);  // no heading: the wireframe keeps its orientation
  auto turned = std::get<OperatorEvent>(
      ok(R"({"type":"drag","object":"p","position":[0.8,0,0.04],"yaw_rad":-1.5})"));
  EXPECT_EQ(turned.event.yaw_rad, std::optional<double>(-1.5));
  EXPECT_EQ(
      std::get<OperatorEvent>(ok(R"({"type":"drag","object":"p","to":"pallet_top","yaw_rad":3})"))
          .event.yaw_rad,
      std::optional<double>(3));

  auto r = std::get<core::OperatorCommand>(
      ok(R"({"type":"robot_available","robot":"robot_3","available":false,"request":2})"));
  EXPECT_EQ(r.kind(), K::kRobotAvailable);
  EXPECT_EQ(std::get<core::command::RobotAvailable>(r.action).robot, "robot_3");
  EXPECT_FALSE(std::get<core::command::RobotAvailable>(r.action).available);
  EXPECT_EQ(r.request, 2u);

  auto a = std::get<core::OperatorCommand>(ok(R"({"type":"approve","request":1,"alternative":3})"));
  EXPECT_EQ(a.kind(), K::kApprove);
  EXPECT_EQ(std::get<core::command::Approve>(a.action).alternative, 3);

  auto i = std::get<core::OperatorCommand>(ok(R"({"type":"interrupt","task":4,"then":"cancel"})"));
  EXPECT_EQ(std::get<core::command::Interrupt>(i.action).task, 4u);
  EXPECT_EQ(std::get<core::command::Interrupt>(i.action).then, "cancel");

  auto m = std::get<MoveByHand>(
      ok(R"({"type":"move_by_hand","object":"obstacle","position":[1.2,-0.6,0.06]})"));
  EXPECT_EQ(m.object, "obstacle");
  EXPECT_DOUBLE_EQ(m.position.y(), -0.6);

  for (const char* t :
       {R"({"type":"retry","request":1})",
        R"({"type":"bypass","request":1,"constraint":"AgentGoalPos_Clear"})",
        R"({"type":"cancel","task":2})", R"({"type":"reject","request":1})", R"({"type":"reload"})",
        R"({"type":"approval","on":false})", R"({"type":"state"})",
        R"({"type":"select","object":"p"})", R"({"type":"release","object":"p"})"}) {
    (void)ok(t);
  }
}

TEST(ProtocolTest, EachRefusalSaysWhatIsWrong) {
  EXPECT_NE(refused("{nope").find("not JSON"), std::string::npos);
  EXPECT_NE(refused("[1]").find("a JSON object"), std::string::npos);
  // A number beyond a double is a refusal too, not an exception (found by the server's test).
  EXPECT_NE(refused(R"({"type":"drag","object":"p","position":[1e999,0,0]})").find("overflow"),
            std::string::npos);
  EXPECT_NE(refused(R"({"v":1})").find("needs \"type\""), std::string::npos);
  EXPECT_NE(refused(R"({"type":"warp"})").find("unknown message type 'warp'"), std::string::npos);
  EXPECT_NE(refused(R"({"type":"retry"})").find("needs \"request\""), std::string::npos);
  EXPECT_NE(refused(R"({"type":"retry","request":"one"})").find("whole number"), std::string::npos);
  EXPECT_NE(refused(R"({"type":"retry","request":1.5})").find("whole number"), std::string::npos);
  EXPECT_NE(refused(R"({"type":"retry","request":1,"robot":"r"})").find("unknown field 'robot'"),
            std::string::npos);
  EXPECT_NE(refused(R"({"type":"cancel","request":1,"task":1})").find("exactly one"),
            std::string::npos);
  EXPECT_NE(refused(R"({"type":"interrupt","task":1,"then":"later"})").find("\"then\""),
            std::string::npos);
  EXPECT_NE(refused(R"({"type":"hello","v":3})").find("version 3"), std::string::npos);
  EXPECT_NE(refused(R"({"type":"drag","object":"p"})").find("exactly one of"), std::string::npos);
  // A heading that is not a finite number of radians.
  const std::string at = R"({"type":"drag","object":"p","position":[0,0,0],"yaw_rad":)";
  EXPECT_NE(refused(at + R"("90"})").find("\"yaw_rad\" must be a number (radians)"),
            std::string::npos);
  EXPECT_NE(refused(at + "null}").find("must be a number"), std::string::npos);
  EXPECT_NE(refused(at + "5000}").find("\"yaw_rad\" is out of range"), std::string::npos);
  EXPECT_NE(refused(at + "1e999}").find("overflow"), std::string::npos);
  EXPECT_NE(refused(R"({"type":"select","object":"p","yaw_rad":1})").find("yaw_rad"),
            std::string::npos);
  EXPECT_NE(refused(R"({"type":"move_by_hand","object":"p"})").find("needs \"position\""),
            std::string::npos);
  EXPECT_NE(refused(R"({"type":"select","object":")" + std::string(257, 'a') + R"("})")
                .find("at most 256"),
            std::string::npos);
  EXPECT_NE(refused(std::string(kMaxMessageBytes + 1, ' ')).find("over the limit"),
            std::string::npos);
  // A name clipped for the message is cut between characters: the reply stays valid UTF-8.
  const std::string greek = "\u03b1";  // two bytes in UTF-8
  std::string name;
  for (int i = 0; i < 30; ++i) name += greek;
  const auto why = refused(R"({"type":")" + name + R"("})");
  EXPECT_NO_THROW((void)nlohmann::json(why).dump()) << why;
  // A refused message keeps its ref when it could be read, for the reply.
  auto m = parse_message(R"({"type":"retry","ref":"x1"})", "operator_1");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().ref, "x1");
}

TEST(ProtocolTest, JsonLinesReadLineByLineAndSkipAnOverlongLineWhole) {
  std::istringstream in(std::string(R"({"type":"hello","operator":"op_9"})") + "\n\n" +
                        "{\"type\":\"select\",\"object\":\"" + std::string(kMaxMessageBytes, 'z') +
                        "\"}\n" + R"({"type":"select","object":"p"})" + "\r\n");
  JsonlSource source(in);
  auto first = source.next();
  ASSERT_TRUE(first && first->message);
  auto second = source.next();  // the empty line is skipped; the long one refused whole
  ASSERT_TRUE(second && second->error);
  EXPECT_EQ(second->line, 3u);
  EXPECT_NE(second->error->message.find("over the size limit"), std::string::npos);
  auto third = source.next();
  ASSERT_TRUE(third && third->message);
  EXPECT_EQ(std::get<OperatorEvent>(*third->message).event.operator_id, "op_9");  // from hello
  EXPECT_FALSE(source.next());
}

}  // namespace
}  // namespace mrs::session
