// The YAML validation toolkit of the scenario loader: key paths, value descriptions, checked
// mappings (Fields), scalars, ranges and vectors. Every failure is a ScenarioError whose message
// starts with the key path.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/scenarios/spelling.h"

namespace hrisim::hri::scenario_yaml {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// The key path used for errors about the document itself.
inline constexpr const char* kTopLevel = "(top level)";

/// `text` with control characters (a NUL in a key would cut what() short) written as \xNN.
std::string Printable(const std::string& text);
/// Throws the ScenarioError "path: reason" (the top level when `path` is empty).
[[noreturn]] void Fail(const std::string& path, const std::string& reason);
/// Throws the top level's ScenarioError for a YAML syntax error, with its line and column counted
/// from 1.
[[noreturn]] void FailSyntax(const YAML::Exception& error);
/// The shortest %g text (6 significant digits at least) that reads back as `v`.
std::string Fmt(double v);
/// A limit as people read it (6 significant digits): joint limits of 2.0943951 print as 2.0944.
std::string FmtLimit(double v);
/// `s` in single quotes, cut after 40 characters.
std::string Quote(const std::string& s);
/// What a node is, for "expected X, got Y" messages.
std::string Describe(const YAML::Node& node);
/// The items with `separator` between them.
std::string Join(const std::vector<std::string>& items, const std::string& separator = ", ");
/// The key path of `key` inside `path`.
std::string Child(const std::string& path, const std::string& key);
/// The key path of item `i` of the list at `path`.
std::string Index(const std::string& path, std::size_t i);

// The keys of one mapping, checked against the allowed ones (unknown and duplicate keys are
// errors).
class Fields {
 public:
  // A null node (`key:` with nothing after it) reads as an empty mapping.
  Fields(const YAML::Node& node, std::string path, std::vector<std::string> allowed)
      : path_(std::move(path)), allowed_(std::move(allowed)) {
    if (!node.IsDefined() || node.IsNull()) return;
    if (!node.IsMap()) Fail(path_, "expected a mapping of keys, got " + Describe(node));
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) {
        Fail(path_, "keys must be plain strings, got " + Describe(entry.first));
      }
      const std::string key = entry.first.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        Fail(Child(path_, key),
             "unknown key" + DidYouMean(key, allowed_) + "; expected one of " + Join(allowed_));
      }
      for (const auto& seen : entries_) {
        if (seen.first == key) Fail(Child(path_, key), "duplicate key");
      }
      entries_.emplace_back(key, entry.second);
    }
  }

  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  std::string PathOf(const std::string& key) const { return Child(path_, key); }
  const std::string& path() const { return path_; }

  // The value of `key` (an undefined node when absent).
  YAML::Node Get(const std::string& key) const {
    const YAML::Node* node = Find(key);
    return node ? *node : YAML::Node(YAML::NodeType::Undefined);
  }
  YAML::Node Require(const std::string& key) const {
    const YAML::Node* node = Find(key);
    if (!node) Fail(PathOf(key), "missing required key");
    return *node;
  }

 private:
  const YAML::Node* Find(const std::string& key) const {
    for (const auto& entry : entries_) {
      if (entry.first == key) return &entry.second;
    }
    return nullptr;
  }

  std::string path_;
  std::vector<std::string> allowed_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

/// A finite number (a quoted scalar is a string, not a number).
double Number(const YAML::Node& node, const std::string& path);
/// `v` with its unit, if any.
std::string WithUnit(double v, const std::string& unit);
/// `value` when it lies in the interval; else the message reads "5000 is outside (0, 3600] s".
double InRange(double value, const std::string& path, double lo, bool lo_open, double hi,
               bool hi_open, const std::string& unit = "");
/// A number > 0.
double Positive(const YAML::Node& node, const std::string& path, const std::string& unit = "");
/// A number >= 0.
double NonNegative(const YAML::Node& node, const std::string& path, const std::string& unit = "");
/// A whole number in [lo, hi].
int Integer(const YAML::Node& node, const std::string& path, int lo, int hi);
/// true or false.
bool Bool(const YAML::Node& node, const std::string& path);
/// Any scalar as text.
std::string String(const YAML::Node& node, const std::string& path);
/// One of `names` (returns its index).
std::size_t Enum(const YAML::Node& node, const std::string& path,
                 const std::vector<std::string>& names);
/// A list of exactly `n` numbers.
std::vector<double> Numbers(const YAML::Node& node, const std::string& path, std::size_t n);
/// A list of 3 numbers.
Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& path);
/// A 3-vector whose norm is at most `max_norm`.
Eigen::Vector3d BoundedVector3(const YAML::Node& node, const std::string& path, double max_norm,
                               const std::string& unit);
/// Fails unless a start time `start` (s) lies within the scenario's `duration`.
void CheckStartsInTime(double start, const std::string& path, double duration);

}  // namespace hrisim::hri::scenario_yaml
