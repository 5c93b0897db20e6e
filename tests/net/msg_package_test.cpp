// ros2/hrisim_msgs is the one description of hrisim's messages: its .msg files (fields by name,
// type and order) equal the DDS types of net/idl/ (parsed here; no key in any), the ROS 2 peer's
// own IDL, the definitions a bag stores (hri's cdr::Definition) and the field lists of the
// documents; its CMakeLists.txt generates every .msg file and package.xml carries hrisim's version.
// No participant, no label.
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hrisim/hri/reports/bag.h"
#include "rosbag2_strict.h"

namespace hrisim {
namespace {

using Fields = std::vector<std::pair<std::string, std::string>>;  // canonical type, name

const std::string kPackage = HRISIM_SOURCE_DIR "/ros2/hrisim_msgs";
const char* kMessages[] = {
    "Push", "PushAck", "Status", "SessionInput", "ControllerReference", "ControllerStatus"};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A .msg field type in one spelling: "pkg/Name" for complex types ("Header" is std_msgs/Header,
// a bare name one of `package`), arrays kept as "[N]" or "[]".
std::string CanonicalMsgType(const std::string& type, const std::string& package) {
  const std::size_t bracket = type.find('[');
  const std::string base = type.substr(0, bracket);
  const std::string suffix = bracket == std::string::npos ? "" : type.substr(bracket);
  static const std::vector<std::string> kPrimitives = {
      "bool",  "byte",   "char",  "float32", "float64", "int8",   "uint8",
      "int16", "uint16", "int32", "uint32",  "int64",   "uint64", "string"};
  for (const std::string& p : kPrimitives) {
    if (base == p) return type;
  }
  if (base.find('/') != std::string::npos) return base + suffix;
  return (base == "Header" ? "std_msgs/" : package + "/") + base + suffix;
}

Fields MsgFile(const std::string& text, const std::string& package,
               std::vector<std::string>* problems) {
  Fields out;
  for (const auto& [type, name] : test::MsgFields(text, problems)) {
    out.emplace_back(CanonicalMsgType(type, package), name);
  }
  return out;
}

// An IDL type in the .msg spelling: "geometry_msgs::msg::dds_::Pose_" -> "geometry_msgs/Pose".
std::string CanonicalIdlType(std::string t) {
  static const std::map<std::string, std::string> kBasic = {{"boolean", "bool"},
                                                            {"double", "float64"},
                                                            {"float", "float32"},
                                                            {"octet", "byte"},
                                                            {"int8", "int8"},
                                                            {"uint8", "uint8"},
                                                            {"int16", "int16"},
                                                            {"uint16", "uint16"},
                                                            {"int32", "int32"},
                                                            {"uint32", "uint32"},
                                                            {"int64", "int64"},
                                                            {"uint64", "uint64"},
                                                            {"string", "string"},
                                                            {"long", "int32"},
                                                            {"unsigned long", "uint32"},
                                                            {"long long", "int64"},
                                                            {"unsigned long long", "uint64"}};
  if (const auto it = kBasic.find(t); it != kBasic.end()) return it->second;
  const std::regex scoped(R"(^(\w+)::msg::dds_::(\w+)_$)");
  std::smatch m;
  if (std::regex_match(t, m, scoped)) return m[1].str() + "/" + m[2].str();
  return "?" + t;
}

// The fields of `struct NAME_ { ... };` in `idl` ("" type when not found); `keys` counts @key.
Fields IdlStruct(const std::string& idl, const std::string& name, int* keys) {
  Fields out;
  const std::size_t at = idl.find("struct " + name + "_ {");
  if (at == std::string::npos) return out;
  const std::size_t end = idl.find("};", at);
  std::istringstream lines(idl.substr(at, end - at));
  std::string line;
  std::getline(lines, line);  // struct NAME_ {
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find("//"));
    if (line.find("@key") != std::string::npos) ++*keys;
    line = std::regex_replace(line, std::regex(R"(@\w+(\([^)]*\))?)"), "");
    std::smatch m;
    if (std::regex_search(line, m, std::regex(R"(^\s*sequence<\s*([\w:]+)\s*>\s+(\w+)\s*;)"))) {
      out.emplace_back(CanonicalIdlType(m[1]) + "[]", m[2]);
    } else if (std::regex_search(line, m,
                                 std::regex(R"(^\s*([\w: ]+?)\s+(\w+)\s*\[\s*(\d+)\s*\]\s*;)"))) {
      out.emplace_back(CanonicalIdlType(m[1]) + "[" + m[3].str() + "]", m[2]);
    } else if (std::regex_search(line, m, std::regex(R"(^\s*([\w: ]+?)\s+(\w+)\s*;)"))) {
      out.emplace_back(CanonicalIdlType(m[1]), m[2]);
    } else if (line.find_first_not_of(" \t") != std::string::npos) {
      out.emplace_back("?", line);
    }
  }
  return out;
}

std::string Text(const Fields& f) {
  std::string out;
  for (const auto& [type, name] : f) out += type + " " + name + "\n";
  return out;
}

std::map<std::string, Fields> PackageMessages() {
  std::map<std::string, Fields> out;
  for (const char* m : kMessages) {
    const std::string text = ReadFile(kPackage + "/msg/" + m + ".msg");
    std::vector<std::string> problems;
    out[m] = MsgFile(text, "hrisim_msgs", &problems);
    EXPECT_FALSE(text.empty()) << m;
    EXPECT_TRUE(problems.empty()) << m << ": " << (problems.empty() ? "" : problems[0]);
  }
  return out;
}

TEST(MsgPackage, ThePackageBuildsEveryMessageWithHrisimsVersion) {
  const std::string cmake = ReadFile(kPackage + "/CMakeLists.txt");
  EXPECT_NE(cmake.find("rosidl_generate_interfaces(${PROJECT_NAME}"), std::string::npos);
  for (const char* m : kMessages) {
    EXPECT_NE(cmake.find(std::string("\"msg/") + m + ".msg\""), std::string::npos) << m;
  }
  const std::string xml = ReadFile(kPackage + "/package.xml");
  EXPECT_NE(xml.find("<name>hrisim_msgs</name>"), std::string::npos);
  EXPECT_NE(xml.find("<version>" HRISIM_VERSION "</version>"), std::string::npos);
  EXPECT_NE(xml.find("<member_of_group>rosidl_interface_packages</member_of_group>"),
            std::string::npos);
  for (const char* dep : {"builtin_interfaces", "geometry_msgs", "std_msgs"}) {
    EXPECT_NE(xml.find(std::string("<depend>") + dep + "</depend>"), std::string::npos) << dep;
  }
}

TEST(MsgPackage, TheIdlCarriesTheMsgFieldsWithoutKeys) {
  const auto msgs = PackageMessages();
  const std::string hrisim = ReadFile(HRISIM_SOURCE_DIR "/net/idl/HrisimMsgs.idl");
  const std::string controller = ReadFile(HRISIM_SOURCE_DIR "/net/idl/ControllerMsgs.idl");
  const std::string peer = ReadFile(HRISIM_SOURCE_DIR "/tests/net/ros2_peer/Ros2Push.idl");
  int keys = 0;
  for (const char* m : {"Push", "PushAck", "Status"}) {
    EXPECT_EQ(Text(IdlStruct(hrisim, m, &keys)), Text(msgs.at(m))) << "HrisimMsgs.idl " << m;
  }
  for (const char* m : {"ControllerReference", "ControllerStatus"}) {
    EXPECT_EQ(Text(IdlStruct(controller, m, &keys)), Text(msgs.at(m)))
        << "ControllerMsgs.idl " << m;
  }
  EXPECT_EQ(Text(IdlStruct(peer, "Push", &keys)), Text(msgs.at("Push"))) << "Ros2Push.idl";
  EXPECT_EQ(keys, 0) << "a ROS 2 type has no key";
  for (const char* file : {"Time", "Header", "Geometry", "JointState", "String"}) {
    EXPECT_EQ(ReadFile(std::string(HRISIM_SOURCE_DIR "/net/idl/") + file + ".idl").find("@key"),
              std::string::npos)
        << file;
  }
}

// The first section of a ros2msg definition, or the section "MSG: `name`".
std::string Section(const std::string& definition, const std::string& name) {
  const std::string separator = "\n" + std::string(80, '=') + "\n";
  if (name.empty()) return definition.substr(0, definition.find(separator));
  const std::size_t at = definition.find(separator + "MSG: " + name + "\n");
  if (at == std::string::npos) return "";
  const std::size_t from = at + separator.size() + 5 + name.size() + 1;
  return definition.substr(from, definition.find(separator, from) - from);
}

TEST(MsgPackage, TheBagsDefinitionsAreTheMsgFiles) {
  const auto msgs = PackageMessages();
  const std::string& input = hri::cdr::Definition("hrisim_msgs/msg/SessionInput");
  EXPECT_EQ(input, ReadFile(kPackage + "/msg/SessionInput.msg").substr(0, input.size()));
  EXPECT_EQ(Text(MsgFile(Section(input, ""), "hrisim_msgs", nullptr)),
            Text(msgs.at("SessionInput")));
  const std::string& status = hri::cdr::Definition("hrisim_msgs/msg/Status");
  EXPECT_EQ(Text(MsgFile(Section(status, ""), "hrisim_msgs", nullptr)), Text(msgs.at("Status")));
  EXPECT_EQ(Text(MsgFile(Section(status, "hrisim_msgs/PushAck"), "hrisim_msgs", nullptr)),
            Text(msgs.at("PushAck")));
}

// The field lists of the documents: docs/EXTERNAL_CONTROLLER.md's blocks of the controller's two
// messages, and docs/REFERENCE.md's row of rt/hrisim/push.
TEST(MsgPackage, TheDocumentsListTheMsgFields) {
  const auto msgs = PackageMessages();
  const std::string external = ReadFile(HRISIM_SOURCE_DIR "/docs/EXTERNAL_CONTROLLER.md");
  for (const char* m : {"ControllerReference", "ControllerStatus"}) {
    const std::string head = std::string("`msg/") + m + ".msg`:\n```\n";
    const std::size_t at = external.find(head);
    ASSERT_NE(at, std::string::npos) << m;
    const std::size_t from = at + head.size();
    const std::string block = external.substr(from, external.find("```", from) - from);
    EXPECT_EQ(Text(MsgFile(block, "hrisim_msgs", nullptr)), Text(msgs.at(m))) << m;
  }
  const std::string reference = ReadFile(HRISIM_SOURCE_DIR "/docs/REFERENCE.md");
  const std::size_t row = reference.find("| `rt/hrisim/push` | `hrisim_msgs::msg::dds_::Push_`: ");
  ASSERT_NE(row, std::string::npos);
  const std::string line = reference.substr(row, reference.find('\n', row) - row);
  std::vector<std::string> listed;
  const std::string fields = line.substr(line.find("Push_`: "));
  const std::regex name(R"(`(\w+)`)");
  for (auto it = std::sregex_iterator(fields.begin(), fields.end(), name);
       it != std::sregex_iterator(); ++it) {
    listed.push_back((*it)[1]);
  }
  std::vector<std::string> expected;
  for (const auto& [type, n] : msgs.at("Push")) expected.push_back(n);
  EXPECT_EQ(listed, expected);
}

}  // namespace
}  // namespace hrisim
