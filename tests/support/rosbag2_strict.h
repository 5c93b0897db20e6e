// A strict reader of rosbag2 bags (SQLite3 storage): what rosbag2 of Humble, Iron and Jazzy needs
// to read a bag whole, rule by rule, as docs/ROS2.md writes them down from rosbag2's sources
// (rosbag2_storage_sqlite3's sqlite_storage.cpp, rosbag2_storage's metadata_io.cpp and yaml.hpp).
// It reads with its own code (SQLite and yaml-cpp only), nothing of hrisim's bag reader.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hrisim::test {

/// One message as a player plays it: in the order of (timestamp, id).
struct StrictMessage {
  std::int64_t id = 0;
  std::int64_t timestamp = 0;
  std::string topic;
  std::vector<std::uint8_t> data;
};

/// What the strict reader found: every broken rule (empty when the bag passes), and what it read.
struct StrictBag {
  std::vector<std::string> problems;
  int schema_version = -1;    ///< as rosbag2 reads it: the schema table, else 2 or 1
  int metadata_version = -1;  ///< metadata.yaml's version
  std::map<std::string, std::string> topic_types;  ///< topic name -> type
  std::map<std::string, std::string> definitions;  ///< type -> encoded_message_definition
  std::map<std::string, std::string> custom_data;  ///< metadata.yaml's custom_data
  std::vector<StrictMessage> messages;             ///< in play order
};

/// Reads the bag in `dir` by the rules for storage schema version `schema` and metadata version
/// `metadata` (those hrisim writes: 4 and 6).
StrictBag ReadStrictRosbag2(const std::string& dir, int schema = 4, int metadata = 6);

/// The fields of a ROS 2 .msg text (one section of a definition): "type name" pairs in order,
/// comments, blank lines, constants and default values left out; `problems` gets every line that
/// is not a field, a constant or a comment.
std::vector<std::pair<std::string, std::string>> MsgFields(const std::string& text,
                                                           std::vector<std::string>* problems);

}  // namespace hrisim::test
