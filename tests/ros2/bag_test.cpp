// A bag of a session (`mrs run --record`, docs/ros2.md) is a rosbag2 bag as ROS 2 Humble's
// sqlite3 storage writes it: the tests open its .db3 with sqlite3's own API, check the schema
// and metadata.yaml against it, and decode the messages by hand (tests/ros2/ros2_decode.hpp)
// back to what the session reported: its report's final poses, its operator messages.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mrs/ros2/bag.hpp"
#include "mrs/ros2/cell_publisher.hpp"
#include "ros2/ros2_decode.hpp"
#include "support/case_study.hpp"
#include "support/case_study_operator.hpp"

namespace mrs::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A fresh folder of the test's own, removed at the end.
class TempDir {
 public:
  TempDir() {
    std::string t = (fs::temp_directory_path() / "mrs-bag-XXXXXX").string();
    path_ = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] fs::path operator/(const std::string& name) const { return fs::path(path_) / name; }

 private:
  std::string path_;
};

struct Row {
  std::int64_t id = 0, stamp = 0;
  std::string topic;
  std::vector<std::uint8_t> data;
};

/// The bag's database, read with sqlite3's own API.
class Db {
 public:
  explicit Db(const fs::path& file) {
    EXPECT_EQ(sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK)
        << file;
  }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  /// Each row of `sql` as its columns' text.
  std::vector<std::vector<std::string>> rows(const std::string& sql) const {
    std::vector<std::vector<std::string>> out;
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    while (s && sqlite3_step(s) == SQLITE_ROW) {
      auto& row = out.emplace_back();
      for (int i = 0; i < sqlite3_column_count(s); ++i) {
        const auto* t = sqlite3_column_text(s, i);
        row.emplace_back(t ? reinterpret_cast<const char*>(t) : "");
      }
    }
    sqlite3_finalize(s);
    return out;
  }
  /// Every message, in the order written (id), with its topic's name.
  std::vector<Row> messages() const {
    std::vector<Row> out;
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db_,
                       "SELECT messages.id, timestamp, topics.name, data FROM messages JOIN topics "
                       "ON messages.topic_id = topics.id ORDER BY messages.id;",
                       -1, &s, nullptr);
    while (s && sqlite3_step(s) == SQLITE_ROW) {
      Row r;
      r.id = sqlite3_column_int64(s, 0);
      r.stamp = sqlite3_column_int64(s, 1);
      r.topic = reinterpret_cast<const char*>(sqlite3_column_text(s, 2));
      const auto* b = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 3));
      r.data.assign(b, b + sqlite3_column_bytes(s, 3));
      out.push_back(std::move(r));
    }
    sqlite3_finalize(s);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

std::vector<std::string> columns(const Db& db, const std::string& table) {
  std::vector<std::string> out;
  for (const auto& r : db.rows("PRAGMA table_info(" + table + ");")) out.push_back(r[1]);
  return out;
}

/// rosbag2's schema of Humble, as the storage plugin creates it (sqlite_storage.cpp).
void expect_rosbag2_schema(const Db& db) {
  std::set<std::string> tables;
  for (const auto& r : db.rows("SELECT name FROM sqlite_master WHERE type='table';"))
    tables.insert(r[0]);
  EXPECT_EQ(tables, (std::set<std::string>{"schema", "metadata", "topics", "messages"}));
  EXPECT_EQ(columns(db, "topics"),
            (std::vector<std::string>{"id", "name", "type", "serialization_format",
                                      "offered_qos_profiles"}));
  EXPECT_EQ(columns(db, "messages"),
            (std::vector<std::string>{"id", "topic_id", "timestamp", "data"}));
  EXPECT_EQ(columns(db, "schema"), (std::vector<std::string>{"schema_version", "ros_distro"}));
  EXPECT_EQ(db.rows("SELECT schema_version, ros_distro FROM schema;"),
            (std::vector<std::vector<std::string>>{{"3", "humble"}}));
  EXPECT_EQ(db.rows("SELECT name FROM sqlite_master WHERE type='index' AND tbl_name='messages';"),
            (std::vector<std::vector<std::string>>{{"timestamp_idx"}}));
}

/// metadata.yaml against the database: the topics, their types and QoS, the counts and times.
void expect_metadata_of(const fs::path& dir, const Db& db) {
  const auto info = YAML::LoadFile((dir / "metadata.yaml").string())["rosbag2_bagfile_information"];
  ASSERT_TRUE(info);
  EXPECT_EQ(info["version"].as<int>(), 5);
  EXPECT_EQ(info["storage_identifier"].as<std::string>(), "sqlite3");
  const std::string file = dir.filename().string() + "_0.db3";
  EXPECT_EQ(info["relative_file_paths"][0].as<std::string>(), file);
  EXPECT_EQ(info["files"][0]["path"].as<std::string>(), file);
  const auto span = db.rows("SELECT COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages;")[0];
  EXPECT_EQ(info["message_count"].as<std::string>(), span[0]);
  EXPECT_EQ(info["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(),
            std::stoll(span[1]));
  EXPECT_EQ(info["duration"]["nanoseconds"].as<std::int64_t>(),
            std::stoll(span[2]) - std::stoll(span[1]));
  EXPECT_EQ(info["files"][0]["message_count"].as<std::string>(), span[0]);
  const auto topics = db.rows(
      "SELECT name, type, serialization_format, offered_qos_profiles, "
      "(SELECT COUNT(*) FROM messages WHERE topic_id = topics.id) FROM topics ORDER BY id;");
  ASSERT_EQ(info["topics_with_message_count"].size(), topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const auto t = info["topics_with_message_count"][i];
    EXPECT_EQ(t["topic_metadata"]["name"].as<std::string>(), topics[i][0]);
    EXPECT_EQ(t["topic_metadata"]["type"].as<std::string>(), topics[i][1]);
    EXPECT_EQ(topics[i][2], "cdr");
    EXPECT_EQ(t["topic_metadata"]["serialization_format"].as<std::string>(), "cdr");
    EXPECT_EQ(t["topic_metadata"]["offered_qos_profiles"].as<std::string>(), topics[i][3]);
    EXPECT_EQ(t["message_count"].as<std::string>(), topics[i][4]) << topics[i][0];
    // The QoS string is itself YAML: one profile, as rosbag2 reads it back.
    const auto qos = YAML::Load(topics[i][3]);
    ASSERT_TRUE(qos.IsSequence() && qos.size() == 1) << topics[i][3];
    EXPECT_EQ(qos[0]["reliability"].as<int>(), 1);  // reliable
    const bool latched = topics[i][0] == "/tf_static" || topics[i][0] == "/mrs/markers" ||
                         topics[i][0] == "/clock" || topics[i][0] == "/mrs/scene" ||
                         topics[i][0].ends_with("/robot_description");
    EXPECT_EQ(qos[0]["durability"].as<int>(), latched ? 1 : 2) << topics[i][0];
    EXPECT_EQ(qos[0]["deadline"]["sec"].as<std::int64_t>(), 9223372036);
  }
}

std::map<std::string, std::string> topic_types(const Db& db) {
  std::map<std::string, std::string> out;
  for (const auto& r : db.rows("SELECT name, type FROM topics;")) out[r[0]] = r[1];
  return out;
}

TEST(BagTest, ARecordedCaseStudyIsARosbag2BagOfWhatTheSessionReported) {
  TempDir tmp;
  const auto dir = tmp / "case_study";
  const auto report_file = tmp / "report.json";
  const auto run = run_mrs("run -q --record " + shell_quoted(dir.string()) + " --report " +
                           shell_quoted(report_file.string()));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::ifstream in(report_file);
  const auto report = json::parse(in);
  Db db(dir / "case_study_0.db3");
  expect_rosbag2_schema(db);
  expect_metadata_of(dir, db);
  EXPECT_EQ(topic_types(db), (std::map<std::string, std::string>{
                                 {"/clock", "rosgraph_msgs/msg/Clock"},
                                 {"/tf_static", "tf2_msgs/msg/TFMessage"},
                                 {"/tf", "tf2_msgs/msg/TFMessage"},
                                 {"/mrs/markers", "visualization_msgs/msg/MarkerArray"},
                                 {"/mrs/arms", "visualization_msgs/msg/MarkerArray"},
                                 {"/robot_1/joint_states", "sensor_msgs/msg/JointState"},
                                 {"/robot_2/joint_states", "sensor_msgs/msg/JointState"},
                                 {"/robot_3/joint_states", "sensor_msgs/msg/JointState"},
                                 {"/robot_1/robot_description", "std_msgs/msg/String"},
                                 {"/robot_2/robot_description", "std_msgs/msg/String"},
                                 {"/robot_3/robot_description", "std_msgs/msg/String"},
                                 {"/mrs/operator", "std_msgs/msg/String"},
                                 {"/mrs/scene", "std_msgs/msg/String"},
                                 {"/mrs/state", "std_msgs/msg/String"}}));

  const auto rows = db.messages();
  ASSERT_FALSE(rows.empty());
  json scene, last_state;
  std::vector<wire::Transform> last_tf, statics;
  std::map<std::string, wire::JointState> last_joints;
  std::map<std::int64_t, json> state_at;  // the page's state frames by timestamp
  std::vector<json> operator_messages;
  std::int64_t last_stamp = 0, last_clock = -1;
  for (const auto& r : rows) {
    if (r.topic == "/mrs/state") state_at[r.stamp] = json::parse(wire::string(r.data));
  }
  for (const auto& r : rows) {
    // In the order written, the timestamps never go back (ros2 bag play reads them so).
    EXPECT_GE(r.stamp, last_stamp) << r.topic;
    last_stamp = r.stamp;
    if (r.topic == "/tf") {
      last_tf = wire::tf_message(r.data);
      for (const auto& t : last_tf)
        EXPECT_EQ(t.header.stamp.sec * 1'000'000'000LL + t.header.stamp.nanosec, r.stamp);
    } else if (r.topic == "/tf_static") {
      statics = wire::tf_message(r.data);
    } else if (r.topic == "/clock") {
      const auto c = wire::clock(r.data);
      last_clock = c.sec * 1'000'000'000LL + c.nanosec;
      EXPECT_EQ(last_clock, r.stamp);
    } else if (r.topic.ends_with("/joint_states")) {
      const auto robot = r.topic.substr(1, r.topic.find('/', 1) - 1);
      auto j = wire::joint_state(r.data);
      // The joints the page was shown at the same instant.
      ASSERT_TRUE(state_at.count(r.stamp)) << r.topic << " at " << r.stamp;
      const auto q = state_at[r.stamp]["robots"][robot]["q"].get<std::vector<double>>();
      EXPECT_EQ(j.position, q) << robot << " at " << r.stamp;
      last_joints[robot] = std::move(j);
    } else if (r.topic == "/mrs/operator") {
      operator_messages.push_back(json::parse(wire::string(r.data)));
    } else if (r.topic == "/mrs/scene") {
      scene = json::parse(wire::string(r.data));
    } else if (r.topic == "/mrs/state") {
      last_state = json::parse(wire::string(r.data));
    } else if (r.topic == "/mrs/markers") {
      EXPECT_NO_THROW((void)wire::marker_array(r.data));
    } else if (r.topic == "/mrs/arms") {
      // Each robot's arm: capsules (cylinders and spheres) in world, by robot.
      std::set<std::string> robots;
      for (const auto& m : wire::marker_array(r.data)) {
        EXPECT_TRUE(m.type == 2 || m.type == 3) << m.type;
        EXPECT_EQ(m.header.frame_id, "world");
        robots.insert(m.ns);
      }
      EXPECT_EQ(robots, (std::set<std::string>{"robot_1", "robot_2", "robot_3"}));
    } else if (r.topic.ends_with("/robot_description")) {
      EXPECT_NE(wire::string(r.data).find("<robot"), std::string::npos);
    }
  }
  EXPECT_EQ(last_clock, last_stamp);
  EXPECT_EQ(scene["type"], "scene");
  // Frames at 30 a second of simulated time at most: while things move, every 34 ms of it (the
  // first 1 ms step past 1/30 s), however fast the unpaced run went through it.
  std::vector<std::int64_t> gaps;
  std::int64_t previous = -1;
  for (const auto& r : rows) {
    if (r.topic != "/tf") continue;
    if (previous >= 0) gaps.push_back(r.stamp - previous);
    previous = r.stamp;
  }
  ASSERT_GT(gaps.size(), 300U);  // the case study's robots move for about 11 s of its 64
  std::sort(gaps.begin(), gaps.end());
  EXPECT_EQ(gaps[gaps.size() / 2], 34'000'000);

  // The robots' bases and the locations under world, as the scene has them.
  std::map<std::string, std::array<double, 3>> static_at;
  for (const auto& t : statics) {
    EXPECT_EQ(t.header.frame_id, "world");
    static_at[t.child_frame_id] = t.translation;
  }
  for (const auto& r : scene["robots"]) {
    const auto base = r["base"].get<std::array<double, 3>>();
    const auto& got = static_at[r["id"].get<std::string>() + "/base_link"];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], base[k], 1e-12) << r["id"];
    EXPECT_EQ(last_joints[r["id"]].name, r["joints"].get<std::vector<std::string>>());
  }
  for (const auto& l : scene["locations"]) {
    const auto centre = l["center"].get<std::array<double, 3>>();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(static_at[l["name"]][k], centre[k], 1e-12) << l["name"];
  }

  // The final poses: the last /tf, each object's box centre as the report has it.
  const auto& final_objects = report["execution"]["objects"];
  ASSERT_EQ(last_tf.size(), final_objects.size());
  for (const auto& t : last_tf) {
    ASSERT_TRUE(final_objects.contains(t.child_frame_id)) << t.child_frame_id;
    const Eigen::Quaterniond q(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]);
    const auto c =
        last_state["objects"][t.child_frame_id]["box"]["center"].get<std::array<double, 3>>();
    const Eigen::Vector3d centre =
        Eigen::Vector3d(t.translation[0], t.translation[1], t.translation[2]) +
        q * Eigen::Vector3d(c[0], c[1], c[2]);
    const auto want = final_objects[t.child_frame_id]["solid"].get<std::array<double, 3>>();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(centre[k], want[k], 1e-9) << t.child_frame_id;
  }
  // On the pallet: the composite the case study ends with.
  EXPECT_EQ(final_objects["metal_part_1+metal_part_2"]["state"], "on pallet_top");

  // The operator messages: the tasks done and the end, as the report counts them.
  ASSERT_FALSE(operator_messages.empty());
  EXPECT_EQ(operator_messages.back()["type"], "end");
  EXPECT_EQ(operator_messages.back()["exit_code"], 0);
  EXPECT_EQ(operator_messages.back()["tasks_done"], report["balance"]["tasks_done"]);
  int done = 0, steps = 0;
  for (const auto& m : operator_messages) {
    if (m["type"] == "task" && m["state"] == "done") ++done;
    if (m["type"] == "step" && m["ok"] == true) ++steps;
  }
  EXPECT_EQ(done, 2);
  EXPECT_GE(steps, 34);  // the weld's 34 steps, then the pallet's
}

TEST(BagTest, ALiveSessionsOperatorMessagesAreInTheBagAsTheSessionWroteThem) {
  TempDir tmp;
  const auto input = tmp / "operator.jsonl";
  {
    std::ofstream f(input);
    for (const auto& l : parts_to_welding_location()) f << l << "\n";
    for (const auto& l : composite_to_pallet()) f << l << "\n";
  }
  const auto dir = tmp / "live";
  const auto out = tmp / "out.jsonl";
  // Standard output to the file, standard error (the log) to the test's output.
  const auto run = run_command("(" + std::string(MRS_CLI) +
                               " run -q --operator jsonl --unpaced --deterministic --record " +
                               shell_quoted(dir.string()) + " < " + shell_quoted(input.string()) +
                               " > " + shell_quoted(out.string()) + ")");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::vector<json> written;
  std::ifstream lines(out);
  for (std::string l; std::getline(lines, l);) written.push_back(json::parse(l));
  std::vector<json> recorded;
  Db db(dir / "live_0.db3");
  for (const auto& r : db.messages()) {
    if (r.topic == "/mrs/operator") recorded.push_back(json::parse(wire::string(r.data)));
  }
  ASSERT_GT(written.size(), 20U);
  EXPECT_EQ(recorded, written);  // the welcome, events, tasks, plans, steps ... the end
  EXPECT_EQ(recorded.front()["type"], "welcome");
}

TEST(BagTest, AFolderThatIsNotNewAndEmptyIsRefusedBeforeTheSessionStarts) {
  TempDir tmp;
  const auto dir = tmp / "used";
  fs::create_directories(dir);
  { std::ofstream(dir / "notes.txt") << "mine\n"; }
  const auto run = run_mrs("run -q --record " + shell_quoted(dir.string()));
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("exists and is not empty"), std::string::npos) << run.out;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  EXPECT_EQ(run.out.find("Events:"), std::string::npos) << "the session ran:\n" << run.out;
  const auto serve = run_mrs("serve --listen 127.0.0.1:0 --record " + shell_quoted(dir.string()));
  EXPECT_EQ(serve.exit_code, 2) << serve.out;
  EXPECT_EQ(serve.out.find("is live"), std::string::npos) << serve.out;

  // Bad input elsewhere (a scenario that is not there): no bag folder is made.
  const auto fresh = tmp / "fresh";
  const auto bad = run_mrs("run -q no-such-scenario.yaml --record " + shell_quoted(fresh.string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_FALSE(fs::exists(fresh));
}

TEST(BagTest, ABagReadsBackInTimestampOrderWithTiesAsWritten) {
  TempDir tmp;
  const auto dir = tmp / "b";
  auto w = mrs::ros2::BagWriter::create(dir.string());
  ASSERT_TRUE(w) << w.error().message;
  const int a = (*w)->add_topic({"/a", "std_msgs/msg/String", {}});
  const int b = (*w)->add_topic({"/b", "std_msgs/msg/String", {true, true}});
  const auto bytes = [](std::uint8_t k) { return std::vector<std::uint8_t>{0, 1, 0, 0, k}; };
  (*w)->write(a, 20, bytes(1));
  (*w)->write(b, 10, bytes(2));
  (*w)->write(a, 20, bytes(3));
  ASSERT_TRUE((*w)->close());
  auto r = mrs::ros2::BagReader::open(dir.string());
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ((*r)->topic_id("/b"), b);
  std::vector<std::uint8_t> order;
  while (auto m = (*r)->next()) order.push_back(m->data.back());
  EXPECT_EQ(order, (std::vector<std::uint8_t>{2, 1, 3}));
  EXPECT_FALSE(mrs::ros2::BagWriter::create(dir.string())) << "a bag over a bag";
}

TEST(ReplayTest, AFolderThatIsNotABagOfASessionIsRefusedSayingWhy) {
  TempDir tmp;
  fs::create_directories(tmp / "empty");
  const auto empty = run_mrs("replay " + shell_quoted((tmp / "empty").string()));
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.out.find("is not a rosbag2 bag: it has no metadata.yaml"), std::string::npos)
      << empty.out;
  const auto none = run_mrs("replay " + shell_quoted((tmp / "none").string()));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.out.find("is not a folder"), std::string::npos) << none.out;
  // A rosbag2 bag, but of something else.
  auto w = mrs::ros2::BagWriter::create((tmp / "other").string());
  ASSERT_TRUE(w);
  (void)(*w)->add_topic({"/chatter", "std_msgs/msg/String", {}});
  ASSERT_TRUE((*w)->close());
  const auto other = run_mrs("replay " + shell_quoted((tmp / "other").string()));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.out.find("not one of an MRS session"), std::string::npos) << other.out;
}

// A remote robot's driver publishes its joint states and robot_description, and the session's
// link to the drivers the clock (docs/dds.md): the cell does not write them again over DDS (one
// writer per topic), but records them in the bag all the same.
TEST(CellPublisherTest, ARemoteRobotsTopicsAndTheClockAreLeftToItsDriverOverDds) {
  mrs::ros2::CellOptions o;
  o.remote_robots = {"robot_2"};
  auto cell =
      mrs::ros2::CellPublisher::start(case_study(), o, std::make_shared<sim::PublishedWorld>());
  ASSERT_TRUE(cell) << cell.error().message;
  std::map<std::string, std::pair<bool, bool>> dds_bag;
  for (const auto& t : (*cell)->topics()) dds_bag[t.name] = {t.dds, t.bag};
  using P = std::pair<bool, bool>;
  EXPECT_EQ(dds_bag["/robot_2/joint_states"], P(false, true));
  EXPECT_EQ(dds_bag["/robot_2/robot_description"], P(false, true));
  EXPECT_EQ(dds_bag["/clock"], P(false, true));
  EXPECT_EQ(dds_bag["/robot_1/joint_states"], P(true, true));
  EXPECT_EQ(dds_bag["/tf"], P(true, true));
  EXPECT_EQ(dds_bag["/mrs/operator"], P(true, true));
  EXPECT_EQ(dds_bag["/mrs/state"], P(false, true));
  EXPECT_TRUE((*cell)->finish());
}

}  // namespace
}  // namespace mrs::testing
