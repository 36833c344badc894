#pragma once

/// A rosbag2 bag in its sqlite3 storage, as ROS 2 Humble's `ros2 bag` writes and reads it
/// (docs/ros2.md, "Recording and replay"): a folder with `metadata.yaml` and one
/// `<folder name>_0.db3`, whose tables are rosbag2's schema version 3 (`schema`, `metadata`,
/// `topics`, `messages` and the index `timestamp_idx`). The messages are CDR as the DDS carries
/// them, with the 4-byte encapsulation header. sqlite3 stays in bag.cpp: this header is plain C++.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/result.hpp"

namespace mrs::ros2 {

/// The QoS a topic's writer offers, in the terms rosbag2 records (`offered_qos_profiles`).
struct OfferedQos {
  bool reliable = true;          ///< else best effort
  bool transient_local = false;  ///< else volatile
  friend bool operator==(const OfferedQos&, const OfferedQos&) = default;
};

/// `offered_qos_profiles` as rosbag2 Humble writes it: a YAML list of one profile, history
/// unknown (3) and depth 0 (a reader cannot see them), deadline, lifespan and lease infinite,
/// liveliness automatic (1).
[[nodiscard]] std::string offered_qos_yaml(const OfferedQos& q);

struct BagTopic {
  std::string name;  ///< the ROS 2 name, e.g. /tf (its DDS topic is rt/tf)
  std::string type;  ///< e.g. tf2_msgs/msg/TFMessage
  OfferedQos qos;
};

/// Why `dir` cannot take a new bag ("" if it can): it exists and is not an empty folder, or
/// its parent is not a folder. Changes nothing.
[[nodiscard]] std::string bag_target_problem(const std::string& dir);

/// Writes one bag; from one thread at a time. Messages are kept in a transaction and committed
/// every few thousand and at close(), which also writes metadata.yaml. A writer destroyed
/// without close() leaves the database with what was committed and no metadata.yaml.
class BagWriter {
 public:
  /// Makes the folder (refused as bag_target_problem says) and the database in it.
  [[nodiscard]] static core::Result<std::unique_ptr<BagWriter>> create(const std::string& dir);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// The topic's id (1, 2, ...), for write().
  int add_topic(const BagTopic& topic);
  /// One message: `stamp_ns` is the bag's timestamp (MRS: the simulated time, in ns), `cdr`
  /// the serialized message with its encapsulation header.
  void write(int topic, std::int64_t stamp_ns, const std::vector<std::uint8_t>& cdr);
  /// Commits and writes metadata.yaml; the first problem met since create(), if any.
  [[nodiscard]] core::Status close();

  [[nodiscard]] const std::string& dir() const noexcept;
  [[nodiscard]] std::uint64_t message_count() const noexcept;

 private:
  struct Impl;
  explicit BagWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct BagMessage {
  int topic = 0;  ///< an id of BagReader::topics()
  std::int64_t stamp_ns = 0;
  std::vector<std::uint8_t> data;
};

/// Reads a bag of the sqlite3 storage: metadata.yaml, then its database's topics and messages
/// in timestamp order (ties in the order written), as `ros2 bag play` does.
class BagReader {
 public:
  /// Fails, saying why, for a folder that is not such a bag (no metadata.yaml, another storage,
  /// no database, a database without rosbag2's tables).
  [[nodiscard]] static core::Result<std::unique_ptr<BagReader>> open(const std::string& dir);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// By id.
  [[nodiscard]] const std::vector<std::pair<int, BagTopic>>& topics() const noexcept;
  /// The id of the topic named `name`, if the bag has it.
  [[nodiscard]] std::optional<int> topic_id(const std::string& name) const;
  /// The next message; nullopt at the end.
  [[nodiscard]] std::optional<BagMessage> next();

 private:
  struct Impl;
  explicit BagReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The text of a std_msgs/msg/String message from its CDR bytes (CDR_LE: the encapsulation,
/// the length with the NUL, the characters, the NUL); nullopt if they are not one.
[[nodiscard]] std::optional<std::string> string_message_text(const std::vector<std::uint8_t>& cdr);

}  // namespace mrs::ros2
