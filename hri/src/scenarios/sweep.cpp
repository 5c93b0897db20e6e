// The sweep file (sweep.h, docs/SWEEP.md): parsing, key paths into the base scenario's YAML tree,
// the grid and the seeded random draws. Every error is a ScenarioError starting with the key path.
#include "hrisim/hri/scenarios/sweep.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "yaml_fields.h"

namespace hrisim::hri {
namespace {

namespace fs = std::filesystem;
using namespace scenario_yaml;  // NOLINT: the loader's toolkit

constexpr long kMaxRuns = 1000000;
constexpr std::size_t kMaxValues = 100000;

// The figures of a run that a sweep collects, by summary.json's names.
const std::vector<std::string> kCollectable = {"max_position_error_m",
                                               "rms_position_error_m",
                                               "max_orientation_error_deg",
                                               "final_position_error_m",
                                               "final_orientation_error_deg",
                                               "final_joint_error_norm_rad",
                                               "observer_error_rms_nm",
                                               "max_push_force_n",
                                               "contact_ticks",
                                               "tool_contact_ticks",
                                               "saturated_ticks",
                                               "dls_ticks",
                                               "safe_mode_ticks",
                                               "non_finite_ticks",
                                               "max_joint_limit_excess_rad",
                                               "tool_table_contact_ticks",
                                               "sim_time_s",
                                               "control_ticks"};

struct Segment {
  std::string key;  // "" for an index
  std::size_t index = 0;
};

// A key path such as `pushes[0].force[2]`; fails naming `where` when it is not one.
std::vector<Segment> ParseKeyPath(const std::string& text, const std::string& where) {
  std::vector<Segment> segments;
  const auto bad = [&](const std::string& why) {
    Fail(where, Quote(text) + " is not a key path (" + why +
                    "; keys joined by '.', list items as [N]: pushes[0].force[2])");
  };
  std::size_t i = 0;
  bool expect_key = true;
  while (i < text.size()) {
    if (expect_key) {
      std::size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) ||
                                 text[j] == '_' || text[j] == '-')) {
        ++j;
      }
      if (j == i) bad("a key is missing at character " + std::to_string(i + 1));
      segments.push_back(Segment{text.substr(i, j - i), 0});
      i = j;
      expect_key = false;
    } else if (text[i] == '.') {
      ++i;
      expect_key = true;
      if (i == text.size()) bad("it ends with '.'");
    } else if (text[i] == '[') {
      const std::size_t close = text.find(']', i);
      if (close == std::string::npos) bad("a '[' is not closed");
      const std::string digits = text.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.size() > 6 ||
          !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        bad("an index must be a whole number >= 0");
      }
      segments.push_back(Segment{"", static_cast<std::size_t>(std::stoul(digits))});
      i = close + 1;
    } else {
      bad("unexpected '" + std::string(1, text[i]) + "' at character " + std::to_string(i + 1));
    }
  }
  if (segments.empty()) bad("it is empty");
  return segments;
}

std::string KindOf(const YAML::Node& node) {
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  if (node.IsScalar()) return "the value " + Quote(node.Scalar());
  return "null";
}

// Sets the key path `segments` of `root` to `value`; fails naming `where`. Missing mapping keys are
// made; list items must exist.
void ApplyKeyPath(YAML::Node root, const std::vector<Segment>& segments, const YAML::Node& value,
                  const std::string& where) {
  YAML::Node cur;
  cur.reset(root);
  std::string so_far;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const Segment& seg = segments[s];
    const bool last = s + 1 == segments.size();
    if (!seg.key.empty()) {
      if (!cur.IsMap() && !cur.IsNull()) {
        Fail(where, (so_far.empty() ? std::string("the scenario") : so_far) + " is " + KindOf(cur) +
                        ", not a mapping, so it has no key " + Quote(seg.key));
      }
      const std::string here = so_far.empty() ? seg.key : so_far + "." + seg.key;
      if (last) {
        cur[seg.key] = YAML::Clone(value);
        return;
      }
      if (!cur[seg.key].IsDefined() || cur[seg.key].IsNull()) {
        if (!segments[s + 1].key.empty()) {
          cur[seg.key] = YAML::Node(YAML::NodeType::Map);
        } else {
          Fail(where, here + " does not exist in the base, so it has no item [" +
                          std::to_string(segments[s + 1].index) + "]");
        }
      }
      YAML::Node next = cur[seg.key];
      cur.reset(next);
      so_far = here;
    } else {
      const std::string here = so_far + "[" + std::to_string(seg.index) + "]";
      if (!cur.IsSequence()) {
        Fail(where, so_far + " is " + KindOf(cur) + ", not a list, so it has no item [" +
                        std::to_string(seg.index) + "]");
      }
      if (seg.index >= cur.size()) {
        const bool top = so_far.find_first_of(".[") == std::string::npos;
        Fail(where, here + " does not exist; " +
                        (top ? "the base has " + std::to_string(cur.size()) + " " + so_far
                             : so_far + " has " + std::to_string(cur.size()) + " items"));
      }
      if (last) {
        cur[seg.index] = YAML::Clone(value);
        return;
      }
      YAML::Node next = cur[seg.index];
      cur.reset(next);
      so_far = here;
    }
  }
}

std::string ToText(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetSeqFormat(YAML::Flow);
  out.SetMapFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

// The number with 12 significant digits: 0.1 * 3 prints as 0.3.
std::string RangeValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::pair<double, double> TwoNumbers(const YAML::Node& node, const std::string& path,
                                     const char* first, const char* second) {
  if (node.IsSequence()) {
    const std::vector<double> v = Numbers(node, path, 2);
    return {v[0], v[1]};
  }
  const Fields f(node, path, {first, second});
  return {Number(f.Require(first), f.PathOf(first)), Number(f.Require(second), f.PathOf(second))};
}

std::vector<std::string> RangeValues(const YAML::Node& node, const std::string& path) {
  const Fields f(node, path, {"start", "stop", "step", "count"});
  const double start = Number(f.Require("start"), f.PathOf("start"));
  const double stop = Number(f.Require("stop"), f.PathOf("stop"));
  if (f.Has("step") == f.Has("count")) Fail(path, "give either 'step' or 'count'");
  std::vector<std::string> values;
  if (f.Has("count")) {
    const int count = Integer(f.Get("count"), f.PathOf("count"), 1, static_cast<int>(kMaxValues));
    for (int k = 0; k < count; ++k) {
      values.push_back(RangeValue(
          count == 1 ? start : start + (stop - start) * k / static_cast<double>(count - 1)));
    }
    return values;
  }
  const double step = Number(f.Get("step"), f.PathOf("step"));
  if (step == 0.0 || (stop - start) * step < 0.0) {
    Fail(f.PathOf("step"), Fmt(step) + " does not lead from " + Fmt(start) + " to " + Fmt(stop));
  }
  const double n = std::floor((stop - start) / step + 1e-9);
  if (n + 1 > static_cast<double>(kMaxValues)) {
    Fail(f.PathOf("step"),
         "gives " + Fmt(n + 1) + " values, more than " + std::to_string(kMaxValues));
  }
  for (long k = 0; k <= static_cast<long>(n); ++k) values.push_back(RangeValue(start + k * step));
  return values;
}

std::vector<std::string> ListValues(const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence()) Fail(path, "expected a list of values, got " + Describe(node));
  if (node.size() == 0) Fail(path, "the list is empty");
  if (node.size() > kMaxValues) Fail(path, "more than " + std::to_string(kMaxValues) + " values");
  std::vector<std::string> values;
  for (std::size_t i = 0; i < node.size(); ++i) values.push_back(ToText(node[i]));
  return values;
}

SweepParameter ParseParameter(const YAML::Node& node, const std::string& path) {
  const Fields f(node, path, {"path", "values", "range", "uniform", "normal", "choice", "group"});
  if (!node.IsMap()) Fail(path, "expected a mapping with 'path' and its values");
  SweepParameter p;
  p.path = String(f.Require("path"), f.PathOf("path"));
  ParseKeyPath(p.path, f.PathOf("path"));
  int kinds = 0;
  for (const char* k : {"values", "range", "uniform", "normal", "choice"}) kinds += f.Has(k);
  if (kinds != 1) {
    Fail(path, "give exactly one of values, range, uniform, normal or choice");
  }
  if (f.Has("values")) {
    p.values = ListValues(f.Get("values"), f.PathOf("values"));
  } else if (f.Has("range")) {
    p.values = RangeValues(f.Get("range"), f.PathOf("range"));
  } else if (f.Has("choice")) {
    p.kind = SweepParameter::Kind::kChoice;
    p.values = ListValues(f.Get("choice"), f.PathOf("choice"));
  } else if (f.Has("uniform")) {
    p.kind = SweepParameter::Kind::kUniform;
    std::tie(p.a, p.b) = TwoNumbers(f.Get("uniform"), f.PathOf("uniform"), "low", "high");
    if (!(p.a < p.b)) Fail(f.PathOf("uniform"), "low must be below high");
  } else {
    p.kind = SweepParameter::Kind::kNormal;
    std::tie(p.a, p.b) = TwoNumbers(f.Get("normal"), f.PathOf("normal"), "mean", "sd");
    if (!(p.b > 0.0)) Fail(f.PathOf("normal"), "sd must be > 0");
  }
  if (f.Has("group")) {
    p.group = String(f.Get("group"), f.PathOf("group"));
    if (p.group.empty()) Fail(f.PathOf("group"), "expected a name, got an empty string");
  }
  return p;
}

// One axis of the grid: a parameter alone, or every parameter of one group.
struct Axis {
  std::vector<std::size_t> parameters;
  std::size_t size = 0;
};

std::vector<Axis> GridAxes(const Sweep& sweep) {
  std::vector<Axis> axes;
  std::map<std::string, std::size_t> group_axis;
  for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
    const SweepParameter& p = sweep.parameters[i];
    if (!p.group.empty()) {
      const auto it = group_axis.find(p.group);
      if (it != group_axis.end()) {
        axes[it->second].parameters.push_back(i);
        continue;
      }
      group_axis[p.group] = axes.size();
    }
    axes.push_back(Axis{{i}, p.values.size()});
  }
  return axes;
}

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A uniform number in [0, 1) from the stream `state` (advanced).
double Uniform01(std::uint64_t& state) {
  state = SplitMix(state);
  return static_cast<double>(state >> 11) * 0x1.0p-53;
}

std::uint64_t Fnv(std::uint64_t h, const std::string& data) {
  for (const char c : data) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool PathPrefix(const std::string& longer, const std::string& shorter) {
  return longer.compare(0, shorter.size(), shorter) == 0 &&
         (longer.size() == shorter.size() || longer[shorter.size()] == '.' ||
          longer[shorter.size()] == '[');
}

std::string ResolveBase(const std::string& base, const std::string& dir) {
  const fs::path p(base);
  std::error_code ec;
  if (p.is_absolute()) {
    if (fs::is_regular_file(p, ec)) return p.string();
    Fail("base", Quote(base) + " not found");
  }
  const fs::path next_to = fs::path(dir.empty() ? "." : dir) / p;
  if (fs::is_regular_file(next_to, ec)) return next_to.lexically_normal().string();
  const std::string shipped_dir = ResolveAssetPath("scenarios");
  const std::string shipped = shipped_dir + "/" + base + (p.extension() == ".yaml" ? "" : ".yaml");
  if (fs::is_regular_file(shipped, ec)) return shipped;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(shipped_dir, ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  Fail("base", Quote(base) + " is neither a file next to the sweep file (" + next_to.string() +
                   ") nor a shipped scenario" + DidYouMean(base, names) +
                   "; shipped: " + Join(names));
}

std::string ReadText(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(what + ": cannot open " + path + " (" + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

SweepFigure ParseFigure(const YAML::Node& node, const std::string& path, const Sweep& sweep) {
  const Fields f(node, path, {"kind", "figure", "x", "y", "by"});
  if (!node.IsMap()) Fail(path, "expected a mapping with kind, figure, x and y");
  SweepFigure fig;
  fig.kind = static_cast<SweepFigure::Kind>(
      Enum(f.Require("kind"), f.PathOf("kind"), {"heatmap", "pass", "line"}));
  const auto parameter = [&](const char* key) {
    const std::string p = String(f.Require(key), f.PathOf(key));
    std::vector<std::string> paths;
    for (const SweepParameter& q : sweep.parameters) paths.push_back(q.path);
    if (std::find(paths.begin(), paths.end(), p) == paths.end()) {
      Fail(f.PathOf(key), Quote(p) + " is not a parameter" + DidYouMean(p, paths) +
                              "; the parameters are " + Join(paths));
    }
    return p;
  };
  if (fig.kind != SweepFigure::Kind::kPass) {
    fig.figure = String(f.Require("figure"), f.PathOf("figure"));
    if (std::find(sweep.collect.begin(), sweep.collect.end(), fig.figure) == sweep.collect.end()) {
      Fail(f.PathOf("figure"),
           Quote(fig.figure) + " is not collected; collect: " + Join(sweep.collect));
    }
  } else if (f.Has("figure")) {
    Fail(f.PathOf("figure"), "a pass figure shows the pass rate, not a figure");
  }
  fig.x = parameter("x");
  if (fig.kind != SweepFigure::Kind::kLine) {
    fig.y = parameter("y");
  } else if (f.Has("y")) {
    Fail(f.PathOf("y"), "a line figure has one parameter, x (split it with 'by')");
  }
  if (f.Has("by")) fig.by = parameter("by");
  return fig;
}

}  // namespace

long Sweep::run_count() const {
  if (random) return count;
  long n = 1;
  for (const Axis& a : GridAxes(*this)) n *= static_cast<long>(a.size);
  return n;
}

const std::vector<std::string>& SweepCollectableFigures() { return kCollectable; }

Sweep ParseSweep(const std::string& yaml_text, const std::string& dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    FailSyntax(e);
  }
  if (!root.IsDefined() || root.IsNull()) Fail(kTopLevel, "the sweep file is empty");
  const Fields f(root, "",
                 {"name", "description", "base", "set", "parameters", "mode", "count", "seed",
                  "collect", "figures", "timeout"});
  if (!root.IsMap()) Fail(kTopLevel, "expected a mapping of keys, got " + Describe(root));
  Sweep sweep;
  sweep.source_text = yaml_text;
  sweep.base_path = ResolveBase(String(f.Require("base"), "base"), dir);
  sweep.base_text = ReadText(sweep.base_path, "base");
  if (f.Has("set")) {
    const YAML::Node set = f.Get("set");
    if (!set.IsMap())
      Fail("set", "expected a mapping of key paths to values, got " + Describe(set));
    for (const auto& entry : set) {
      const std::string key = String(entry.first, "set");
      const std::string where = "set.'" + key + "'";
      ParseKeyPath(key, where);
      sweep.set.emplace_back(key, ToText(entry.second));
    }
  }
  const YAML::Node list = f.Require("parameters");
  if (!list.IsSequence() || list.size() == 0) {
    Fail("parameters", "expected a list of parameters, got " + Describe(list));
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = Index("parameters", i);
    sweep.parameters.push_back(ParseParameter(list[i], path));
    for (std::size_t j = 0; j < i; ++j) {
      if (sweep.parameters[j].path == sweep.parameters[i].path) {
        Fail(path + ".path",
             Quote(sweep.parameters[i].path) + " is already parameters[" + std::to_string(j) + "]");
      }
    }
  }
  if (f.Has("mode")) sweep.random = Enum(f.Get("mode"), "mode", {"grid", "random"}) == 1;
  if (sweep.random) {
    if (!f.Has("count") || !f.Has("seed")) Fail("mode", "a random sweep needs count and seed");
    sweep.count = Integer(f.Get("count"), "count", 1, static_cast<int>(kMaxRuns));
    const YAML::Node seed = f.Get("seed");
    sweep.seed = static_cast<std::uint64_t>(Integer(seed, "seed", 0, 2147483647));
    std::map<std::string, std::size_t> group_size;
    for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
      const SweepParameter& p = sweep.parameters[i];
      if (p.group.empty()) continue;
      const std::string path = Index("parameters", i);
      if (p.kind == SweepParameter::Kind::kUniform || p.kind == SweepParameter::Kind::kNormal) {
        Fail(path + ".group", "a draw from a distribution cannot be in a group");
      }
      const auto [it, fresh] = group_size.emplace(p.group, p.values.size());
      if (!fresh && it->second != p.values.size()) {
        Fail(path, "group " + Quote(p.group) + " has " + std::to_string(it->second) +
                       " values, this parameter " + std::to_string(p.values.size()));
      }
    }
  } else {
    for (const char* key : {"count", "seed"}) {
      if (f.Has(key)) Fail(key, std::string("only for mode: random"));
    }
    for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
      const SweepParameter& p = sweep.parameters[i];
      if (p.kind != SweepParameter::Kind::kValues) {
        Fail(Index("parameters", i), "a random draw (uniform, normal, choice) needs mode: random");
      }
    }
    for (const Axis& axis : GridAxes(sweep)) {
      for (const std::size_t i : axis.parameters) {
        if (sweep.parameters[i].values.size() != axis.size) {
          Fail(Index("parameters", i) + ".values",
               "group " + Quote(sweep.parameters[i].group) + " has " + std::to_string(axis.size) +
                   " values in parameters[" + std::to_string(axis.parameters[0]) + "], this one " +
                   std::to_string(sweep.parameters[i].values.size()));
        }
      }
    }
    double runs = 1.0;
    for (const Axis& axis : GridAxes(sweep)) runs *= static_cast<double>(axis.size);
    if (runs > kMaxRuns) {
      Fail("parameters",
           "the grid has " + Fmt(runs) + " runs, more than " + std::to_string(kMaxRuns));
    }
  }
  if (f.Has("collect")) {
    const YAML::Node c = f.Get("collect");
    if (!c.IsSequence()) Fail("collect", "expected a list of figures, got " + Describe(c));
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string name = String(c[i], Index("collect", i));
      if (std::find(kCollectable.begin(), kCollectable.end(), name) == kCollectable.end()) {
        Fail(Index("collect", i), Quote(name) + " is not a figure of a run" +
                                      DidYouMean(name, kCollectable) + "; expected one of " +
                                      Join(kCollectable));
      }
      sweep.collect.push_back(name);
    }
  } else {
    sweep.collect = {"max_position_error_m", "max_orientation_error_deg",
                     "final_joint_error_norm_rad"};
  }
  if (f.Has("timeout")) {
    sweep.timeout =
        InRange(Number(f.Get("timeout"), "timeout"), "timeout", 0.0, true, 86400.0, false, "s");
  }
  if (f.Has("figures")) {
    const YAML::Node figs = f.Get("figures");
    if (!figs.IsSequence()) Fail("figures", "expected a list of figures, got " + Describe(figs));
    for (std::size_t i = 0; i < figs.size(); ++i) {
      sweep.figures.push_back(ParseFigure(figs[i], Index("figures", i), sweep));
    }
  } else if (!sweep.collect.empty()) {
    const std::vector<SweepParameter>& p = sweep.parameters;
    const std::string by2 = p.size() > 2 ? p[2].path : "";
    if (p.size() >= 2) {
      sweep.figures.push_back(
          {SweepFigure::Kind::kHeatMap, sweep.collect[0], p[0].path, p[1].path, by2});
      sweep.figures.push_back({SweepFigure::Kind::kPass, "", p[0].path, p[1].path, by2});
    }
    sweep.figures.push_back(
        {SweepFigure::Kind::kLine, sweep.collect[0], p[0].path, "", p.size() > 1 ? p[1].path : ""});
  }
  // Every parameter's path must reach into the base: try run 0's tree.
  {
    YAML::Node tree = YAML::Load(sweep.base_text);
    for (const auto& [key, value] : sweep.set) {
      ApplyKeyPath(tree, ParseKeyPath(key, "set"), YAML::Load(value), "set.'" + key + "'");
    }
    for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
      const std::string where = Index("parameters", i) + ".path";
      ApplyKeyPath(tree, ParseKeyPath(sweep.parameters[i].path, where), YAML::Node(0.0), where);
    }
  }
  return sweep;
}

Sweep LoadSweepFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ScenarioError("cannot open sweep file (it is a directory)");
  Sweep sweep = ParseSweep(ReadText(path, "sweep file"), fs::path(path).parent_path().string());
  sweep.source_path = path;
  return sweep;
}

std::vector<std::string> SweepRunValues(const Sweep& sweep, long index) {
  const long n = sweep.run_count();
  if (index < 0 || index >= n) {
    throw ScenarioError("run " + std::to_string(index) + " does not exist; the sweep has " +
                        std::to_string(n) + " runs (0 to " + std::to_string(n - 1) + ")");
  }
  std::vector<std::string> values(sweep.parameters.size());
  if (!sweep.random) {
    const std::vector<Axis> axes = GridAxes(sweep);
    long rest = index;
    for (std::size_t a = axes.size(); a-- > 0;) {
      const std::size_t k = static_cast<std::size_t>(rest % static_cast<long>(axes[a].size));
      rest /= static_cast<long>(axes[a].size);
      for (const std::size_t i : axes[a].parameters) values[i] = sweep.parameters[i].values[k];
    }
    return values;
  }
  std::map<std::string, std::size_t> group_pick;
  for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
    const SweepParameter& p = sweep.parameters[i];
    // Each (seed, run, parameter or group) has a stream of its own.
    std::uint64_t state =
        SplitMix(sweep.seed ^ SplitMix(static_cast<std::uint64_t>(index) * 0x9e3779b97f4a7c15ULL ^
                                       Fnv(0xcbf29ce484222325ULL,
                                           p.group.empty() ? p.path : "group:" + p.group)));
    switch (p.kind) {
      case SweepParameter::Kind::kUniform:
        values[i] = Fmt(p.a + (p.b - p.a) * Uniform01(state));
        break;
      case SweepParameter::Kind::kNormal: {
        const double u1 = 1.0 - Uniform01(state);  // (0, 1]
        const double u2 = Uniform01(state);
        values[i] = Fmt(p.a + p.b * std::sqrt(-2.0 * std::log(u1)) *
                                  std::cos(2.0 * 3.14159265358979323846 * u2));
        break;
      }
      case SweepParameter::Kind::kValues:
      case SweepParameter::Kind::kChoice: {
        const std::size_t k = std::min(
            p.values.size() - 1, static_cast<std::size_t>(Uniform01(state) * p.values.size()));
        values[i] = p.values[k];
        break;
      }
    }
  }
  return values;
}

std::string SweepRunYaml(const Sweep& sweep, long index) {
  const std::vector<std::string> values = SweepRunValues(sweep, index);
  YAML::Node tree = YAML::Load(sweep.base_text);
  for (const auto& [key, value] : sweep.set) {
    ApplyKeyPath(tree, ParseKeyPath(key, "set"), YAML::Load(value), "set.'" + key + "'");
  }
  for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
    const std::string where = Index("parameters", i) + ".path";
    ApplyKeyPath(tree, ParseKeyPath(sweep.parameters[i].path, where), YAML::Load(values[i]), where);
  }
  YAML::Emitter out;
  out << tree;
  return std::string(out.c_str()) + "\n";
}

Scenario SweepRunScenario(const Sweep& sweep, long index) {
  const std::string text = SweepRunYaml(sweep, index);
  try {
    return ParseScenario(text);
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    const std::string key = message.substr(0, message.find(": "));
    const std::vector<std::string> values = SweepRunValues(sweep, index);
    std::size_t best = sweep.parameters.size(), best_length = 0;
    for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
      const std::string& p = sweep.parameters[i].path;
      if ((PathPrefix(key, p) || PathPrefix(p, key)) &&
          std::min(key.size(), p.size()) >= best_length) {
        best = i;
        best_length = std::min(key.size(), p.size());
      }
    }
    if (best < sweep.parameters.size()) {
      throw ScenarioError(Index("parameters", best) + " (run " + std::to_string(index) + ", " +
                          sweep.parameters[best].path + " = " + values[best] + "): " + message);
    }
    std::string run = "run " + std::to_string(index) + " (";
    for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
      run += (i ? ", " : "") + sweep.parameters[i].path + " = " + values[i];
    }
    throw ScenarioError(run + "): " + message);
  }
}

std::string SweepHash(const Sweep& sweep) {
  std::uint64_t h = Fnv(0xcbf29ce484222325ULL, sweep.source_text);
  h = Fnv(h, std::string(1, '\0'));
  return Hex(Fnv(h, sweep.base_text));
}

std::string AssetsHash() {
  const fs::path root(AssetsDir());
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->is_regular_file(ec)) files.push_back(fs::relative(it->path(), root, ec).string());
  }
  std::sort(files.begin(), files.end());
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const std::string& name : files) {
    h = Fnv(h, name + '\0');
    std::ifstream in(root / name, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    h = Fnv(h, text.str() + '\0');
  }
  return Hex(h);
}

}  // namespace hrisim::hri
