// The YAML validation toolkit of the scenario loader (yaml_fields.h): messages, scalars, ranges and
// lists of numbers.
#include "yaml_fields.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hrisim::hri::scenario_yaml {

// Control characters (a NUL in a key would cut what() short) are written as \xNN.
std::string Printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out.push_back(c);
    } else {
      const char* hex = "0123456789abcdef";
      out += {'\\', 'x', hex[u >> 4], hex[u & 15]};
    }
  }
  return out;
}

[[noreturn]] void Fail(const std::string& path, const std::string& reason) {
  throw ScenarioError(Printable((path.empty() ? std::string(kTopLevel) : path) + ": " + reason));
}

[[noreturn]] void FailSyntax(const YAML::Exception& error) {
  // Marks are 0-based; people count lines from 1.
  std::string reason = "YAML syntax error";
  if (!error.mark.is_null()) {
    reason += " at line " + std::to_string(error.mark.line + 1) + ", column " +
              std::to_string(error.mark.column + 1);
  }
  Fail(kTopLevel, reason + ": " + error.msg);
}

// The shortest %g text (6 significant digits at least) that reads back as `v`.
std::string Fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// A limit as people read it (6 significant digits): joint limits of 2.0943951 print as 2.0944.
std::string FmtLimit(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Quote(const std::string& s) {
  constexpr std::size_t kMax = 40;
  return "'" + (s.size() > kMax ? s.substr(0, kMax) + "..." : s) + "'";
}

// What a node is, for "expected X, got Y" messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return (node.Tag() == "!" ? "the quoted string " : "") + Quote(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string Child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// ---- scalars ----------------------------------------------------------------------------------

double Number(const YAML::Node& node, const std::string& path) {
  // Quoted scalars carry the tag "!": "5" is a string, not a number.
  if (!node.IsScalar() || node.Tag() == "!") Fail(path, "expected a number, got " + Describe(node));
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) {
    Fail(path, "expected a number, got " + Describe(node));
  }
  if (!std::isfinite(value)) Fail(path, Quote(node.Scalar()) + " is not a finite number");
  return value;
}

std::string WithUnit(double v, const std::string& unit) {
  return unit.empty() ? Fmt(v) : Fmt(v) + " " + unit;
}

// `value` must lie in the interval; the message reads "5000 is outside (0, 3600] s".
double InRange(double value, const std::string& path, double lo, bool lo_open, double hi,
               bool hi_open, const std::string& unit) {
  const bool above_lo = lo_open ? value > lo : value >= lo;
  const bool below_hi = hi_open ? value < hi : value <= hi;
  if (above_lo && below_hi) return value;
  if (std::isinf(hi)) {
    Fail(path, WithUnit(value, unit) + " must be " + (lo_open ? "> " : ">= ") + Fmt(lo) +
                   (unit.empty() ? "" : " " + unit));
  }
  Fail(path, Fmt(value) + " is outside " + (lo_open ? "(" : "[") + Fmt(lo) + ", " + Fmt(hi) +
                 (hi_open ? ")" : "]") + (unit.empty() ? "" : " " + unit));
}

double Positive(const YAML::Node& node, const std::string& path, const std::string& unit) {
  return InRange(Number(node, path), path, 0.0, true, kInf, false, unit);
}

double NonNegative(const YAML::Node& node, const std::string& path, const std::string& unit) {
  return InRange(Number(node, path), path, 0.0, false, kInf, false, unit);
}

int Integer(const YAML::Node& node, const std::string& path, int lo, int hi) {
  if (!node.IsScalar() || node.Tag() == "!") {
    Fail(path, "expected an integer, got " + Describe(node));
  }
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value) ||
      value != std::floor(value)) {
    Fail(path, "expected an integer, got " + Describe(node));
  }
  if (value < lo || value > hi) {
    Fail(path, Fmt(value) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(value);
}

bool Bool(const YAML::Node& node, const std::string& path) {
  bool value = false;
  if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<bool>::decode(node, value)) {
    Fail(path, "expected true or false, got " + Describe(node));
  }
  return value;
}

std::string String(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) Fail(path, "expected a string, got " + Describe(node));
  return node.Scalar();
}

// One of `names` (returns its index).
std::size_t Enum(const YAML::Node& node, const std::string& path,
                 const std::vector<std::string>& names) {
  if (!node.IsScalar()) Fail(path, "expected one of " + Join(names) + ", got " + Describe(node));
  const std::string s = node.Scalar();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == s) return i;
  }
  Fail(path, Quote(s) + " is not one of " + Join(names));
}

// ---- lists of numbers -------------------------------------------------------------------------

std::vector<double> Numbers(const YAML::Node& node, const std::string& path, std::size_t n) {
  const std::string expected = "expected " + std::to_string(n) + " numbers";
  if (!node.IsSequence()) Fail(path, expected + ", got " + Describe(node));
  if (node.size() != n) Fail(path, expected + ", got " + std::to_string(node.size()));
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) values[i] = Number(node[i], Index(path, i));
  return values;
}

Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& path) {
  const std::vector<double> v = Numbers(node, path, 3);
  return {v[0], v[1], v[2]};
}

// A 3-vector whose norm is at most `max_norm`.
Eigen::Vector3d BoundedVector3(const YAML::Node& node, const std::string& path, double max_norm,
                               const std::string& unit) {
  const Eigen::Vector3d v = Vector3(node, path);
  if (v.norm() > max_norm) {
    Fail(path, "norm " + Fmt(v.norm()) + " " + unit + " is above " + Fmt(max_norm) + " " + unit);
  }
  return v;
}

void CheckStartsInTime(double start, const std::string& path, double duration) {
  if (start > duration) {
    Fail(path,
         Fmt(start) + " s is after the end of the scenario (duration " + Fmt(duration) + " s)");
  }
}

}  // namespace hrisim::hri::scenario_yaml
