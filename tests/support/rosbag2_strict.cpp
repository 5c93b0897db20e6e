#include "rosbag2_strict.h"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

namespace hrisim::test {
namespace {

namespace fs = std::filesystem;

const std::set<std::string>& Primitives() {
  static const std::set<std::string> kPrimitives = {
      "bool",   "byte",  "char",   "float32", "float64", "int8",   "uint8",  "int16",
      "uint16", "int32", "uint32", "int64",   "uint64",  "string", "wstring"};
  return kPrimitives;
}

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// The base type of a field type: "float64[7]" -> "float64", "string<=8" -> "string".
std::string BaseType(const std::string& type) {
  std::string t = type.substr(0, type.find('['));
  return t.substr(0, t.find("<="));
}

class Db {
 public:
  explicit Db(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      error_ = db_ ? sqlite3_errmsg(db_) : "cannot open";
    }
  }
  ~Db() { sqlite3_close(db_); }
  const std::string& error() const { return error_; }
  // Runs `sql`, calling `row` per row; returns "" or SQLite's error.
  std::string Query(const std::string& sql, const std::function<void(sqlite3_stmt*)>& row) const {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db_);
      sqlite3_finalize(stmt);
      return why;
    }
    int rc = 0;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) row(stmt);
    const std::string why = rc == SQLITE_DONE ? "" : sqlite3_errmsg(db_);
    sqlite3_finalize(stmt);
    return why;
  }
  bool TableExists(const std::string& table) const {
    bool found = false;
    Query("SELECT name FROM sqlite_master WHERE type='table' AND name='" + table + "'",
          [&found](sqlite3_stmt*) { found = true; });
    return found;
  }
  // The columns of `table`: name -> (declared type, NOT NULL).
  std::map<std::string, std::pair<std::string, bool>> Columns(const std::string& table) const {
    std::map<std::string, std::pair<std::string, bool>> out;
    Query("PRAGMA table_info(" + table + ")", [&out](sqlite3_stmt* s) {
      out[Text(s, 1)] = {Text(s, 2), sqlite3_column_int(s, 3) != 0};
    });
    return out;
  }
  static std::string Text(sqlite3_stmt* s, int column) {
    const unsigned char* t = sqlite3_column_text(s, column);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  sqlite3* db_ = nullptr;
  std::string error_;
};

// The metadata of rosbag2_storage (metadata_io.cpp of Humble; yaml.hpp of Iron and Jazzy):
// every key the decoder of `version` reads, with the conversion it applies. Returns the
// topic name -> message_count it lists.
struct MetadataRead {
  int version = -1;
  std::uint64_t message_count = 0, start = 0, duration = 0;
  std::map<std::string, std::uint64_t> topic_counts;
  std::map<std::string, std::string> topic_types;
  std::vector<std::string> files;
  std::map<std::string, std::string> custom;
};

void ReadMetadata(const YAML::Node& info, int wanted, const std::string& where,
                  std::vector<std::string>& problems, MetadataRead& out) {
  auto need = [&](const YAML::Node& parent, const char* key, const std::string& path) {
    const YAML::Node n = parent[key];
    if (!n) problems.push_back(where + ": " + path + key + " missing");
    return n;
  };
  auto as_u64 = [&](const YAML::Node& n, const std::string& path) -> std::uint64_t {
    try {
      return n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      problems.push_back(where + ": " + path + " is not an unsigned 64-bit integer");
      return 0;
    }
  };
  auto as_string = [&](const YAML::Node& n, const std::string& path) -> std::string {
    if (!n.IsScalar()) {
      problems.push_back(where + ": " + path + " is not a string");
      return "";
    }
    return n.as<std::string>();
  };
  if (!info || !info.IsMap()) {
    problems.push_back(where + ": not a map of the bag's metadata");
    return;
  }
  const YAML::Node v = need(info, "version", "");
  if (!v) return;
  try {
    out.version = v.as<int>();
  } catch (const YAML::Exception&) {
    problems.push_back(where + ": version is not an integer");
    return;
  }
  // 6 is the first version whose decoder reads custom_data (Iron, Jazzy); 7 requires each topic's
  // type_description_hash, 8 ros_distro, 9 the QoS profiles as a list.
  if (out.version != wanted) {
    problems.push_back(where + ": version " + std::to_string(out.version) + ", expected " +
                       std::to_string(wanted) +
                       (out.version < 6 ? " (custom_data is read from version 6 on)" : ""));
  }
  if (const YAML::Node n = need(info, "storage_identifier", "")) {
    if (as_string(n, "storage_identifier") != "sqlite3") {
      problems.push_back(where + ": storage_identifier is not sqlite3");
    }
  }
  if (const YAML::Node d = need(info, "duration", "")) {
    if (const YAML::Node n = need(d, "nanoseconds", "duration.")) {
      out.duration = as_u64(n, "duration.nanoseconds");
    }
  }
  if (const YAML::Node d = need(info, "starting_time", "")) {
    if (const YAML::Node n = need(d, "nanoseconds_since_epoch", "starting_time.")) {
      out.start = as_u64(n, "starting_time.nanoseconds_since_epoch");
    }
  }
  if (const YAML::Node n = need(info, "message_count", "")) {
    out.message_count = as_u64(n, "message_count");
  }
  if (const YAML::Node topics = need(info, "topics_with_message_count", "")) {
    if (!topics.IsSequence()) {
      problems.push_back(where + ": topics_with_message_count is not a list");
    } else {
      for (std::size_t k = 0; k < topics.size(); ++k) {
        const std::string path = "topics_with_message_count[" + std::to_string(k) + "].";
        const YAML::Node meta = need(topics[k], "topic_metadata", path);
        const YAML::Node count = need(topics[k], "message_count", path);
        if (!meta) continue;
        std::string name;
        for (const char* key : {"name", "type", "serialization_format", "offered_qos_profiles"}) {
          // offered_qos_profiles: a string from version 4 to 8 (a list from 9).
          if (const YAML::Node n = need(meta, key, path + "topic_metadata.")) {
            const std::string value = as_string(n, path + "topic_metadata." + key);
            if (std::string(key) == "name") name = value;
            if (std::string(key) == "type") out.topic_types[name] = value;
            if (std::string(key) == "serialization_format" && value != "cdr") {
              problems.push_back(where + ": " + path + "serialization_format '" + value +
                                 "' is not cdr");
            }
          }
        }
        if (count) out.topic_counts[name] = as_u64(count, path + "message_count");
      }
    }
  }
  if (const YAML::Node files = need(info, "relative_file_paths", "")) {
    if (!files.IsSequence()) {
      problems.push_back(where + ": relative_file_paths is not a list");
    } else {
      for (const YAML::Node& f : files) out.files.push_back(as_string(f, "relative_file_paths[]"));
    }
  }
  for (const char* key : {"compression_format", "compression_mode"}) {  // from version 3
    if (const YAML::Node n = need(info, key, "")) {
      if (!as_string(n, key).empty()) {
        problems.push_back(where + ": " + key + " is not empty (a compressed bag)");
      }
    }
  }
  if (const YAML::Node files = need(info, "files", "")) {  // from version 5
    if (!files.IsSequence() || files.size() != out.files.size()) {
      problems.push_back(where + ": files is not a list of one entry per relative_file_paths");
    } else {
      for (std::size_t k = 0; k < files.size(); ++k) {
        const std::string path = "files[" + std::to_string(k) + "].";
        if (const YAML::Node n = need(files[k], "path", path)) {
          if (as_string(n, path + "path") != out.files[k]) {
            problems.push_back(where + ": " + path + "path is not relative_file_paths[k]");
          }
        }
        if (const YAML::Node s = need(files[k], "starting_time", path)) {
          if (const YAML::Node n = need(s, "nanoseconds_since_epoch", path + "starting_time.")) {
            if (as_u64(n, path + "starting_time") != out.start) {
              problems.push_back(where + ": " + path + "starting_time is not the bag's");
            }
          }
        }
        if (const YAML::Node d = need(files[k], "duration", path)) {
          if (const YAML::Node n = need(d, "nanoseconds", path + "duration.")) {
            if (as_u64(n, path + "duration") != out.duration) {
              problems.push_back(where + ": " + path + "duration is not the bag's");
            }
          }
        }
        if (const YAML::Node n = need(files[k], "message_count", path)) {
          if (as_u64(n, path + "message_count") != out.message_count) {
            problems.push_back(where + ": " + path + "message_count is not the bag's");
          }
        }
      }
    }
  }
  if (out.version >= 6) {  // read as unordered_map<string, string> whenever version >= 6
    const YAML::Node custom = need(info, "custom_data", "");
    if (custom && !custom.IsMap()) {
      problems.push_back(where + ": custom_data is not a map");
    } else if (custom) {
      for (const auto& kv : custom) {
        if (!kv.second.IsScalar()) {
          problems.push_back(where + ": custom_data." + kv.first.as<std::string>() +
                             " is not a string");
        } else {
          out.custom[kv.first.as<std::string>()] = kv.second.as<std::string>();
        }
      }
    }
  }
}

// A message definition in the ros2msg encoding (rosbag2_cpp's local_message_definition_source):
// the type's .msg text, then per dependency a line of 80 '=', "MSG: pkg/Name" and its text; every
// complex field type of every section has its section.
void CheckDefinition(const std::string& type, const std::string& text,
                     std::vector<std::string>& problems) {
  const std::string separator = "\n" + std::string(80, '=') + "\n";
  std::vector<std::pair<std::string, std::string>> sections;  // pkg/Name, text
  const std::string package = type.substr(0, type.find('/'));
  std::size_t at = 0;
  std::string name = package + "/" + type.substr(type.rfind('/') + 1);
  for (;;) {
    const std::size_t next = text.find(separator, at);
    sections.emplace_back(name, text.substr(at, next == std::string::npos ? next : next - at));
    if (next == std::string::npos) break;
    at = next + separator.size();
    if (text.compare(at, 5, "MSG: ") != 0) {
      problems.push_back(type + ": a section after the separator does not start with 'MSG: '");
      return;
    }
    const std::size_t eol = text.find('\n', at);
    name = text.substr(at + 5, eol == std::string::npos ? eol : eol - at - 5);
    at = eol == std::string::npos ? text.size() : eol + 1;
  }
  std::set<std::string> defined;
  for (const auto& [section, body] : sections) {
    const std::size_t slash = section.find('/');
    if (slash == std::string::npos || section.find('/', slash + 1) != std::string::npos) {
      problems.push_back(type + ": section 'MSG: " + section + "' is not pkg/Name");
    }
    defined.insert(section);
  }
  for (const auto& [section, body] : sections) {
    std::vector<std::string> bad;
    const auto fields = MsgFields(body, &bad);
    for (const std::string& b : bad) problems.push_back(type + ": " + section + ": " + b);
    if (fields.empty() && section != "std_msgs/Empty") {
      problems.push_back(type + ": " + section + " has no field");
    }
    const std::string context = section.substr(0, section.find('/'));
    for (const auto& [field_type, field_name] : fields) {
      const std::string base = BaseType(field_type);
      if (Primitives().count(base) > 0) continue;
      // "Header" means std_msgs/Header; "Point" a type of the section's own package.
      std::string full = base.find('/') != std::string::npos ? base
                         : base == "Header"                  ? "std_msgs/Header"
                                                             : context + "/" + base;
      if (const std::size_t m = full.find("/msg/"); m != std::string::npos) {
        full = full.substr(0, m) + "/" + full.substr(m + 5);
      }
      if (defined.count(full) == 0) {
        problems.push_back(type + ": " + section + "." + field_name + " is of type " + full +
                           ", which has no MSG: section");
      }
    }
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> MsgFields(const std::string& text,
                                                           std::vector<std::string>* problems) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const std::string body = Trim(line.substr(0, line.find('#')));
    if (body.empty()) continue;
    std::istringstream words(body);
    std::string type, name;
    words >> type >> name;
    if (name.find('=') != std::string::npos || body.find('=') != std::string::npos) {
      continue;  // a constant: TYPE NAME=VALUE
    }
    const std::string base = BaseType(type);
    const bool type_ok = !base.empty() && std::all_of(base.begin(), base.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/';
    });
    const bool name_ok = !name.empty() && std::islower(static_cast<unsigned char>(name[0])) &&
                         std::all_of(name.begin(), name.end(), [](char c) {
                           return std::islower(static_cast<unsigned char>(c)) ||
                                  std::isdigit(static_cast<unsigned char>(c)) || c == '_';
                         });
    if (!type_ok || !name_ok) {
      if (problems) problems->push_back("'" + line + "' is not a field");
      continue;
    }
    out.emplace_back(type, name);  // what follows the name is a default value
  }
  return out;
}

StrictBag ReadStrictRosbag2(const std::string& dir, int schema, int metadata) {
  StrictBag bag;
  std::vector<std::string>& problems = bag.problems;
  // metadata.yaml, as SequentialReader reads it first.
  MetadataRead meta;
  try {
    const YAML::Node root = YAML::LoadFile((fs::path(dir) / "metadata.yaml").string());
    ReadMetadata(root["rosbag2_bagfile_information"], metadata, "metadata.yaml", problems, meta);
  } catch (const YAML::Exception& e) {
    problems.push_back(std::string("metadata.yaml: ") + e.what());
    return bag;
  }
  bag.metadata_version = meta.version;
  bag.custom_data = meta.custom;
  if (meta.files.size() != 1) {
    problems.push_back("metadata.yaml: relative_file_paths does not name one file");
    return bag;
  }
  const std::string path = (fs::path(dir) / meta.files[0]).string();
  if (!fs::is_regular_file(path)) {
    problems.push_back(meta.files[0] + ": missing");
    return bag;
  }
  Db db(path);
  if (!db.error().empty()) {
    problems.push_back(meta.files[0] + ": " + db.error());
    return bag;
  }
  // read_db_schema_version: the schema table's first row, else 2 (offered_qos_profiles in
  // topics) or 1.
  if (db.TableExists("schema")) {
    const auto cols = db.Columns("schema");
    if (cols.count("schema_version") == 0 || cols.count("ros_distro") == 0) {
      problems.push_back("schema: expected columns schema_version and ros_distro");
    }
    int rows = 0;
    db.Query("SELECT schema_version, ros_distro FROM schema", [&](sqlite3_stmt* s) {
      if (rows++ == 0) bag.schema_version = sqlite3_column_int(s, 0);
      if (sqlite3_column_type(s, 1) != SQLITE_TEXT) {
        problems.push_back("schema: ros_distro is not text");
      }
    });
    if (rows != 1) problems.push_back("schema: " + std::to_string(rows) + " rows, expected 1");
  } else {
    bag.schema_version = db.Columns("topics").count("offered_qos_profiles") > 0 ? 2 : 1;
    problems.push_back(
        "no schema table: rosbag2 reads the file as schema version " +
        std::to_string(bag.schema_version) +
        ", so it reads neither the metadata table (version 3) nor message_definitions (4)");
  }
  if (bag.schema_version != schema) {
    problems.push_back("schema version " + std::to_string(bag.schema_version) + ", expected " +
                       std::to_string(schema));
  }
  // The tables and columns sqlite_storage.cpp of Iron and Jazzy create and query.
  const std::map<std::string, std::vector<std::string>> kTables = {
      {"metadata", {"id", "metadata_version", "metadata"}},
      {"topics",
       {"id", "name", "type", "serialization_format", "offered_qos_profiles",
        "type_description_hash"}},
      {"message_definitions",
       {"id", "topic_type", "encoding", "encoded_message_definition", "type_description_hash"}},
      {"messages", {"id", "topic_id", "timestamp", "data"}},
  };
  for (const auto& [table, columns] : kTables) {
    if (!db.TableExists(table)) {
      problems.push_back("table " + table + " missing");
      continue;
    }
    const auto have = db.Columns(table);
    for (const std::string& c : columns) {
      const auto it = have.find(c);
      if (it == have.end()) {
        problems.push_back(table + "." + c + " missing");
      } else if (c != "id" && !it->second.second) {
        problems.push_back(table + "." + c + " is not NOT NULL");
      }
    }
  }
  if (!problems.empty()) return bag;
  // The storage's metadata (read_metadata at schema >= 3): its last row, if any, decodes.
  std::string stored;
  int stored_version = -1;
  db.Query("SELECT metadata_version, metadata FROM metadata ORDER BY id", [&](sqlite3_stmt* s) {
    stored_version = sqlite3_column_int(s, 0);
    stored = Db::Text(s, 1);
  });
  if (stored_version >= 0) {
    MetadataRead table_meta;
    try {
      ReadMetadata(YAML::Load(stored), metadata, "the metadata table", problems, table_meta);
    } catch (const YAML::Exception& e) {
      problems.push_back(std::string("the metadata table: ") + e.what());
    }
    if (table_meta.version != stored_version) {
      problems.push_back("the metadata table: metadata_version is not its YAML's version");
    }
    if (table_meta.message_count != meta.message_count || table_meta.custom != meta.custom) {
      problems.push_back("the metadata table and metadata.yaml differ");
    }
  }
  // Topics and their definitions (get_all_message_definitions at schema >= 4).
  std::map<std::int64_t, std::string> topic_names;
  db.Query("SELECT id, name, type, serialization_format FROM topics ORDER BY id",
           [&](sqlite3_stmt* s) {
             const std::string name = Db::Text(s, 1);
             topic_names[sqlite3_column_int64(s, 0)] = name;
             bag.topic_types[name] = Db::Text(s, 2);
             if (Db::Text(s, 3) != "cdr") {
               problems.push_back("topic " + name + ": serialization_format is not cdr");
             }
           });
  std::map<std::string, int> definition_rows;
  db.Query(
      "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions ORDER BY "
      "id",
      [&](sqlite3_stmt* s) {
        const std::string type = Db::Text(s, 0);
        ++definition_rows[type];
        if (Db::Text(s, 1) != "ros2msg") {
          problems.push_back(type + ": definition encoding '" + Db::Text(s, 1) +
                             "' is not ros2msg");
        }
        bag.definitions[type] = Db::Text(s, 2);
      });
  for (const auto& [name, type] : bag.topic_types) {
    if (definition_rows[type] != 1) {
      problems.push_back(type + " (" + name + "): " + std::to_string(definition_rows[type]) +
                         " message_definitions rows, expected 1");
    } else {
      CheckDefinition(type, bag.definitions[type], problems);
    }
    if (meta.topic_types.count(name) == 0 || meta.topic_types[name] != type) {
      problems.push_back("metadata.yaml does not list " + name + " as " + type);
    }
  }
  // Messages in play order (read_next: ORDER BY timestamp, id): the order of their ids, so that a
  // player plays them as they were written.
  std::map<std::string, std::uint64_t> counts;
  std::int64_t previous_id = -1, min_t = 0, max_t = 0;
  db.Query("SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id",
           [&](sqlite3_stmt* s) {
             StrictMessage m;
             m.id = sqlite3_column_int64(s, 0);
             const auto topic = topic_names.find(sqlite3_column_int64(s, 1));
             m.timestamp = sqlite3_column_int64(s, 2);
             const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 3));
             m.data.assign(data, data + sqlite3_column_bytes(s, 3));
             if (topic == topic_names.end()) {
               problems.push_back("message " + std::to_string(m.id) + ": unknown topic_id");
               return;
             }
             m.topic = topic->second;
             if (m.id < previous_id) {
               problems.push_back("message " + std::to_string(m.id) + " (" + m.topic +
                                  ") plays before message " + std::to_string(previous_id) +
                                  ", written before it (timestamp " + std::to_string(m.timestamp) +
                                  ")");
             }
             previous_id = m.id;
             // CDR_LE (XCDR1) encapsulation, as rmw_cyclonedds serializes.
             if (m.data.size() < 4 || m.data[0] != 0 || m.data[1] != 1 || m.data[2] != 0 ||
                 m.data[3] != 0) {
               problems.push_back("message " + std::to_string(m.id) + ": not CDR_LE");
             }
             if (bag.messages.empty()) min_t = m.timestamp;
             max_t = m.timestamp;
             ++counts[m.topic];
             bag.messages.push_back(std::move(m));
           });
  if (min_t < 0) problems.push_back("a timestamp is negative");
  if (meta.message_count != bag.messages.size()) {
    problems.push_back("metadata.yaml: message_count " + std::to_string(meta.message_count) +
                       ", the storage holds " + std::to_string(bag.messages.size()));
  }
  for (const auto& [name, count] : meta.topic_counts) {
    if (counts[name] != count) {
      problems.push_back("metadata.yaml: " + name + " counts " + std::to_string(count) +
                         ", the storage holds " + std::to_string(counts[name]));
    }
  }
  if (!bag.messages.empty() && (meta.start != static_cast<std::uint64_t>(min_t) ||
                                meta.duration != static_cast<std::uint64_t>(max_t - min_t))) {
    problems.push_back("metadata.yaml: starting_time and duration are not the stamps' span");
  }
  return bag;
}

}  // namespace hrisim::test
