#include "mrs/ros2/bag.hpp"

#include <fmt/format.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

namespace mrs::ros2 {
namespace fs = std::filesystem;
namespace {

/// rosbag2's sqlite3 schema of ROS 2 Humble (rosbag2_storage_default_plugins 0.15.4 and later:
/// the `schema` table with the version and the distribution, and `metadata`).
constexpr int kSchemaVersion = 3;
constexpr const char* kSchema =
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
    "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
    "metadata TEXT NOT NULL);"
    "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
    "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
    "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
    "INSERT INTO schema (schema_version, ros_distro) VALUES (3, 'humble');";
/// metadata.yaml's version as Humble writes it.
constexpr int kMetadataVersion = 5;
/// Messages per transaction.
constexpr std::uint64_t kCommitEvery = 2000;

core::Failure<core::Error> fail(std::string m) { return core::Failure{core::Error{std::move(m)}}; }

std::string sqlite_error(sqlite3* db, const std::string& what) {
  return fmt::format("{}: {}", what, db ? sqlite3_errmsg(db) : "out of memory");
}

/// A prepared statement, finalized on scope exit.
struct Statement {
  Statement(sqlite3* db, const char* sql) { sqlite3_prepare_v2(db, sql, -1, &s, nullptr); }
  ~Statement() { sqlite3_finalize(s); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* s = nullptr;
};

std::string column_text(sqlite3_stmt* s, int i) {
  const auto* t = sqlite3_column_text(s, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

std::string offered_qos_yaml(const OfferedQos& q) {
  // rmw's enums: reliability 1 reliable, 2 best effort; durability 1 transient local, 2
  // volatile; history 3 unknown; liveliness 1 automatic. Infinite durations as rmw gives them
  // (INT64_MAX ns) split into seconds and nanoseconds.
  constexpr const char* kInfinite = "    sec: 9223372036\n    nsec: 854775807\n";
  return fmt::format(
      "- history: 3\n  depth: 0\n  reliability: {}\n  durability: {}\n  deadline:\n{}"
      "  lifespan:\n{}  liveliness: 1\n  liveliness_lease_duration:\n{}"
      "  avoid_ros_namespace_conventions: false",
      q.reliable ? 1 : 2, q.transient_local ? 1 : 2, kInfinite, kInfinite, kInfinite);
}

std::string bag_target_problem(const std::string& dir) {
  std::error_code ec;
  const fs::path p(dir);
  if (dir.empty()) return "--record wants a folder";
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) return dir + " exists and is not a folder";
    if (!fs::is_empty(p, ec)) return dir + " exists and is not empty: give a new folder";
    return "";
  }
  auto whole = fs::absolute(p, ec).lexically_normal();
  if (!whole.has_filename()) whole = whole.parent_path();  // "bags/x/"
  const auto parent = whole.parent_path();
  if (!fs::is_directory(parent, ec)) return "the folder " + parent.string() + " does not exist";
  return "";
}

// ---- writing

struct BagWriter::Impl {
  std::string dir, file;
  sqlite3* db = nullptr;
  sqlite3_stmt* insert = nullptr;
  bool in_transaction = false;
  std::optional<std::string> failed;
  struct Topic {
    BagTopic topic;
    std::uint64_t count = 0;
  };
  std::map<int, Topic> topics;
  std::uint64_t count = 0, uncommitted = 0;
  std::int64_t first_ns = std::numeric_limits<std::int64_t>::max(), last_ns = 0;

  ~Impl() {
    if (in_transaction) sqlite3_exec(db, "COMMIT;", nullptr, nullptr, nullptr);
    sqlite3_finalize(insert);
    sqlite3_close(db);
  }
  bool exec(const char* sql, const char* what) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) == SQLITE_OK) return true;
    if (!failed) failed = fmt::format("{}: {}: {}", file, what, err ? err : "?");
    sqlite3_free(err);
    return false;
  }
  void begin() {
    if (!in_transaction) in_transaction = exec("BEGIN TRANSACTION;", "begin");
  }
  void commit() {
    if (in_transaction) exec("COMMIT;", "commit");
    in_transaction = false;
    uncommitted = 0;
  }
  [[nodiscard]] std::string metadata_yaml() const;
};

BagWriter::BagWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BagWriter::~BagWriter() = default;

core::Result<std::unique_ptr<BagWriter>> BagWriter::create(const std::string& dir) {
  if (auto why = bag_target_problem(dir); !why.empty()) return fail(why);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fail(fmt::format("cannot make {}: {}", dir, ec.message()));
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  auto name = fs::absolute(fs::path(dir)).lexically_normal().filename().string();
  if (name.empty()) name = fs::absolute(fs::path(dir)).lexically_normal().parent_path().filename();
  impl->file = name + "_0.db3";
  const auto path = (fs::path(dir) / impl->file).string();
  if (sqlite3_open_v2(path.c_str(), &impl->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                      nullptr) != SQLITE_OK)
    return fail(sqlite_error(impl->db, "cannot make " + path));
  // As rosbag2's default (write-optimized) profile: the journal in memory, no fsync per commit.
  impl->exec("PRAGMA journal_mode=MEMORY; PRAGMA synchronous=OFF;", "pragmas");
  if (!impl->exec(kSchema, "the rosbag2 schema")) return fail(*impl->failed);
  if (sqlite3_prepare_v2(impl->db,
                         "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);", -1,
                         &impl->insert, nullptr) != SQLITE_OK)
    return fail(sqlite_error(impl->db, path));
  static_assert(kSchemaVersion == 3);
  return std::unique_ptr<BagWriter>(new BagWriter(std::move(impl)));
}

int BagWriter::add_topic(const BagTopic& topic) {
  auto& d = *impl_;
  Statement st(d.db,
               "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) "
               "VALUES (?, ?, 'cdr', ?);");
  const auto qos = offered_qos_yaml(topic.qos);
  sqlite3_bind_text(st.s, 1, topic.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 2, topic.type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 3, qos.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(st.s) != SQLITE_DONE && !d.failed)
    d.failed = sqlite_error(d.db, d.file + ": topic " + topic.name);
  const int id = static_cast<int>(sqlite3_last_insert_rowid(d.db));
  d.topics[id] = Impl::Topic{topic, 0};
  return id;
}

void BagWriter::write(int topic, std::int64_t stamp_ns, const std::vector<std::uint8_t>& cdr) {
  auto& d = *impl_;
  const auto t = d.topics.find(topic);
  if (t == d.topics.end() || d.insert == nullptr) return;
  d.begin();
  sqlite3_bind_int64(d.insert, 1, stamp_ns);
  sqlite3_bind_int(d.insert, 2, topic);
  sqlite3_bind_blob(d.insert, 3, cdr.data(), static_cast<int>(cdr.size()), SQLITE_STATIC);
  if (sqlite3_step(d.insert) != SQLITE_DONE && !d.failed)
    d.failed = sqlite_error(d.db, d.file + ": a message of " + t->second.topic.name);
  sqlite3_reset(d.insert);
  sqlite3_clear_bindings(d.insert);
  ++t->second.count;
  ++d.count;
  d.first_ns = std::min(d.first_ns, stamp_ns);
  d.last_ns = std::max(d.last_ns, stamp_ns);
  if (++d.uncommitted >= kCommitEvery) d.commit();
}

std::string BagWriter::Impl::metadata_yaml() const {
  const std::int64_t start = count == 0 ? 0 : first_ns;
  const std::int64_t duration = count == 0 ? 0 : last_ns - first_ns;
  std::string out = fmt::format(
      "rosbag2_bagfile_information:\n  version: {}\n  storage_identifier: sqlite3\n"
      "  duration:\n    nanoseconds: {}\n  starting_time:\n    nanoseconds_since_epoch: {}\n"
      "  message_count: {}\n  topics_with_message_count:\n",
      kMetadataVersion, duration, start, count);
  for (const auto& [id, t] : topics) {
    // The QoS as a double-quoted YAML string, its line breaks escaped, as rosbag2 writes it.
    std::string qos;
    for (char c : offered_qos_yaml(t.topic.qos))
      qos += c == '\n' ? std::string("\\n") : std::string(1, c);
    out += fmt::format(
        "    - topic_metadata:\n        name: {}\n        type: {}\n"
        "        serialization_format: cdr\n        offered_qos_profiles: \"{}\"\n"
        "      message_count: {}\n",
        t.topic.name, t.topic.type, qos, t.count);
  }
  out += fmt::format(
      "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - {}\n"
      "  files:\n    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: {}\n"
      "      duration:\n        nanoseconds: {}\n      message_count: {}\n",
      file, file, start, duration, count);
  return out;
}

core::Status BagWriter::close() {
  auto& d = *impl_;
  d.commit();
  if (d.failed) return fail(*d.failed);
  const auto path = fs::path(d.dir) / "metadata.yaml";
  std::ofstream out(path);
  out << d.metadata_yaml();
  out.close();
  if (!out) return fail("cannot write " + path.string());
  return core::ok();
}

const std::string& BagWriter::dir() const noexcept { return impl_->dir; }
std::uint64_t BagWriter::message_count() const noexcept { return impl_->count; }

// ---- reading

struct BagReader::Impl {
  sqlite3* db = nullptr;
  sqlite3_stmt* messages = nullptr;
  std::vector<std::pair<int, BagTopic>> topics;
  ~Impl() {
    sqlite3_finalize(messages);
    sqlite3_close(db);
  }
};

BagReader::BagReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BagReader::~BagReader() = default;

core::Result<std::unique_ptr<BagReader>> BagReader::open(const std::string& dir) {
  const auto meta = fs::path(dir) / "metadata.yaml";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return fail(dir + " is not a folder (a rosbag2 bag is one)");
  if (!fs::exists(meta, ec)) return fail(dir + " is not a rosbag2 bag: it has no metadata.yaml");
  std::string file;
  try {
    const auto info = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
    if (!info) return fail(meta.string() + " has no rosbag2_bagfile_information");
    const auto storage = info["storage_identifier"].as<std::string>("");
    if (storage != "sqlite3")
      return fail(
          fmt::format("{}: the storage is '{}'; only sqlite3 is read", meta.string(), storage));
    const auto files = info["relative_file_paths"];
    if (!files || !files.IsSequence() || files.size() != 1)
      return fail(meta.string() + ": only a bag of one database file is read");
    file = files[0].as<std::string>();
  } catch (const YAML::Exception& e) {
    return fail(fmt::format("{}: {}", meta.string(), e.what()));
  }
  // rosbag2 names the file relative to the bag's folder (older bags: with the folder's name).
  auto path = fs::path(dir) / file;
  if (!fs::exists(path, ec)) path = fs::path(dir) / fs::path(file).filename();
  if (!fs::exists(path, ec))
    return fail(fmt::format("{}: its database {} is not there", dir, file));
  auto impl = std::make_unique<Impl>();
  if (sqlite3_open_v2(path.c_str(), &impl->db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
    return fail(sqlite_error(impl->db, "cannot open " + path.string()));
  {
    Statement st(impl->db, "SELECT id, name, type, serialization_format FROM topics ORDER BY id;");
    if (st.s == nullptr)
      return fail(sqlite_error(impl->db, path.string() + " has no rosbag2 topics table"));
    while (sqlite3_step(st.s) == SQLITE_ROW) {
      BagTopic t{column_text(st.s, 1), column_text(st.s, 2), {}};
      impl->topics.emplace_back(sqlite3_column_int(st.s, 0), std::move(t));
    }
  }
  if (sqlite3_prepare_v2(impl->db,
                         "SELECT topic_id, timestamp, data FROM messages "
                         "ORDER BY timestamp, id;",
                         -1, &impl->messages, nullptr) != SQLITE_OK)
    return fail(sqlite_error(impl->db, path.string() + " has no rosbag2 messages table"));
  return std::unique_ptr<BagReader>(new BagReader(std::move(impl)));
}

const std::vector<std::pair<int, BagTopic>>& BagReader::topics() const noexcept {
  return impl_->topics;
}

std::optional<int> BagReader::topic_id(const std::string& name) const {
  for (const auto& [id, t] : impl_->topics) {
    if (t.name == name) return id;
  }
  return std::nullopt;
}

std::optional<BagMessage> BagReader::next() {
  if (sqlite3_step(impl_->messages) != SQLITE_ROW) return std::nullopt;
  BagMessage m;
  m.topic = sqlite3_column_int(impl_->messages, 0);
  m.stamp_ns = sqlite3_column_int64(impl_->messages, 1);
  const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(impl_->messages, 2));
  const int n = sqlite3_column_bytes(impl_->messages, 2);
  if (blob && n > 0) m.data.assign(blob, blob + n);
  return m;
}

std::optional<std::string> string_message_text(const std::vector<std::uint8_t>& cdr) {
  if (cdr.size() < 9 || cdr[0] != 0x00 || cdr[1] != 0x01) return std::nullopt;
  const std::uint32_t n = std::uint32_t{cdr[4]} | std::uint32_t{cdr[5]} << 8 |
                          std::uint32_t{cdr[6]} << 16 | std::uint32_t{cdr[7]} << 24;
  if (n == 0 || cdr.size() < 8 + std::size_t{n} || cdr[8 + n - 1] != 0) return std::nullopt;
  return std::string(cdr.begin() + 8, cdr.begin() + 8 + (n - 1));
}

}  // namespace mrs::ros2
