// The runs of a sweep and their outputs (sweep_results.h): a run measured by RunMetrics without a
// log, its result file, results.csv, summary.json and the figures.
#include "hrisim/hri/reports/sweep_results.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {

namespace fs = std::filesystem;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// A numeric parameter with more distinct values than this is put into kBins equal bins.
constexpr std::size_t kMaxCategories = 20;
constexpr int kBins = 10;
constexpr std::size_t kWorstRuns = 5;

double Figure(const RunMetrics& m, const std::string& name) {
  if (name == "max_position_error_m") return m.max_position_error;
  if (name == "rms_position_error_m") return m.rms_position_error();
  if (name == "max_orientation_error_deg") return m.max_orientation_error * kRadToDeg;
  if (name == "final_position_error_m") return m.final_position_error;
  if (name == "final_orientation_error_deg") return m.final_orientation_error * kRadToDeg;
  if (name == "final_joint_error_norm_rad") return m.final_joint_error;
  if (name == "observer_error_rms_nm") return m.observer_error_rms();
  if (name == "max_push_force_n") return m.max_push_force;
  if (name == "contact_ticks") return static_cast<double>(m.contact_ticks);
  if (name == "tool_contact_ticks") return static_cast<double>(m.tool_contact_ticks);
  if (name == "saturated_ticks") return static_cast<double>(m.saturated_ticks);
  if (name == "dls_ticks") return static_cast<double>(m.dls_ticks);
  if (name == "safe_mode_ticks") return static_cast<double>(m.safe_mode_ticks);
  if (name == "non_finite_ticks") return static_cast<double>(m.non_finite_ticks);
  if (name == "max_joint_limit_excess_rad") return m.max_joint_limit_excess;
  if (name == "tool_table_contact_ticks") {
    const auto pair = m.contact_pair_ticks.find("tool/table");
    return pair == m.contact_pair_ticks.end() ? 0.0 : static_cast<double>(pair->second);
  }
  if (name == "sim_time_s") return m.sim_time;
  if (name == "control_ticks") return static_cast<double>(m.ticks);
  return kNan;
}

// %.17g: the number reads back as itself.
std::string Exact(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void WriteAtomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* out = std::fopen(temp.c_str(), "w");
  if (out == nullptr) throw OutputError(path + ": cannot write (" + std::strerror(errno) + ")");
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  const bool closed = std::fclose(out) == 0;
  if (!written || !closed) {
    std::remove(temp.c_str());
    throw OutputError(path + ": cannot write (" + std::strerror(errno) + ")");
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    std::remove(temp.c_str());
    throw OutputError(path + ": cannot rename into place (" + std::strerror(errno) + ")");
  }
}

bool ParseNumber(const std::string& text, double& v) {
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(v);
}

// Where each run falls along one parameter: a category per distinct value, or a bin of a numeric
// parameter with many values.
struct AxisMap {
  std::vector<std::string> labels;
  std::vector<double> positions;  // numeric value (or bin centre) of each label; NaN if not numeric
  std::vector<int> of_run;        // label of each run index
};

AxisMap MapAxis(const Sweep& sweep, std::size_t parameter,
                const std::vector<std::vector<std::string>>& values) {
  AxisMap map;
  const SweepParameter& p = sweep.parameters[parameter];
  std::vector<std::string> order = p.values;  // the file's order for lists and ranges
  std::set<std::string> distinct;
  bool numeric = true;
  for (const auto& run : values) {
    double v = 0.0;
    distinct.insert(run[parameter]);
    numeric = numeric && ParseNumber(run[parameter], v);
  }
  if (order.empty()) order.assign(distinct.begin(), distinct.end());
  if (numeric && distinct.size() > kMaxCategories) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& run : values) {
      const double v = std::strtod(run[parameter].c_str(), nullptr);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    const double width = hi > lo ? (hi - lo) / kBins : 1.0;
    for (int b = 0; b < kBins; ++b) {
      const double centre = lo + (b + 0.5) * width;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.4g", centre);
      map.labels.push_back(buf);
      map.positions.push_back(centre);
    }
    for (const auto& run : values) {
      const double v = std::strtod(run[parameter].c_str(), nullptr);
      map.of_run.push_back(std::clamp(static_cast<int>((v - lo) / width), 0, kBins - 1));
    }
    return map;
  }
  if (numeric) {
    std::sort(order.begin(), order.end(), [](const std::string& a, const std::string& b) {
      return std::strtod(a.c_str(), nullptr) < std::strtod(b.c_str(), nullptr);
    });
  }
  for (const std::string& label : order) {
    if (std::find(map.labels.begin(), map.labels.end(), label) != map.labels.end()) continue;
    map.labels.push_back(label);
    map.positions.push_back(numeric ? std::strtod(label.c_str(), nullptr) : kNan);
  }
  for (const auto& run : values) {
    map.of_run.push_back(static_cast<int>(
        std::find(map.labels.begin(), map.labels.end(), run[parameter]) - map.labels.begin()));
  }
  return map;
}

std::size_t ParameterIndex(const Sweep& sweep, const std::string& path) {
  for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
    if (sweep.parameters[i].path == path) return i;
  }
  return sweep.parameters.size();
}

// A file name made of the figure's words.
std::string FileWord(const std::string& text) {
  std::string out;
  for (const char c : text) {
    out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  }
  while (out.find("__") != std::string::npos) out.replace(out.find("__"), 2, "_");
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

std::string GnuplotString(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// `text` in single quotes for sh ('\\'' for a quote).
std::string ShQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string Tics(const AxisMap& axis) {
  std::string out = "(";
  for (std::size_t i = 0; i < axis.labels.size(); ++i) {
    out += (i ? ", " : "") + GnuplotString(axis.labels[i]) + " " + std::to_string(i);
  }
  return out + ")";
}

}  // namespace

SweepRunResult RunSweepRun(const Sweep& sweep, long index) {
  SweepRunResult result;
  result.index = index;
  result.figures.assign(sweep.collect.size(), kNan);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  Scenario scenario;
  try {
    scenario = SweepRunScenario(sweep, index);
  } catch (const std::exception& e) {
    result.status = "invalid";
    result.message = e.what();
    result.wall = elapsed();
    return result;
  }
  try {
    Session session(scenario);
    RunMetrics metrics(scenario);
    while (!session.done()) {
      session.Tick();
      metrics.Add(session.last());
    }
    for (std::size_t i = 0; i < sweep.collect.size(); ++i) {
      result.figures[i] = Figure(metrics, sweep.collect[i]);
    }
    result.passed = true;
    for (const Check& c : metrics.Checks()) {
      result.passed = result.passed && c.passed;
      if (!c.passed) result.failed_checks.push_back(c.name);
    }
    for (const control::Reflex& r : metrics.reflexes) result.reflexes.push_back(r.name);
    result.trajectory_hash = metrics.trajectory_hash();
  } catch (const std::exception& e) {
    result.status = "error";
    result.message = e.what();
  }
  result.wall = elapsed();
  return result;
}

std::string SweepRunPath(const std::string& dir, long index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06ld.json", index);
  return (fs::path(dir) / "runs" / name).string();
}

void WriteSweepRunResult(const std::string& dir, const Sweep& sweep, const SweepRunResult& r) {
  nlohmann::json figures = nlohmann::json::object();
  for (std::size_t i = 0; i < sweep.collect.size() && i < r.figures.size(); ++i) {
    figures[sweep.collect[i]] =
        std::isnan(r.figures[i]) ? nlohmann::json() : nlohmann::json(r.figures[i]);
  }
  nlohmann::json values = nlohmann::json::object();
  const std::vector<std::string> run_values = SweepRunValues(sweep, r.index);
  for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
    values[sweep.parameters[i].path] = run_values[i];
  }
  const nlohmann::json json = {{"index", r.index},
                               {"status", r.status},
                               {"message", r.message},
                               {"values", values},
                               {"figures", figures},
                               {"passed", r.passed},
                               {"failed_checks", r.failed_checks},
                               {"reflexes", r.reflexes},
                               {"trajectory_hash", r.trajectory_hash},
                               {"wall_s", r.wall}};
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "runs", ec);
  WriteAtomically(SweepRunPath(dir, r.index), json.dump(1) + "\n");
}

std::optional<SweepRunResult> ReadSweepRunResult(const std::string& dir, const Sweep& sweep,
                                                 long index) {
  std::ifstream in(SweepRunPath(dir, index));
  if (!in) return std::nullopt;
  try {
    const nlohmann::json json = nlohmann::json::parse(in);
    SweepRunResult r;
    r.index = json.at("index").get<long>();
    if (r.index != index) return std::nullopt;
    r.status = json.at("status").get<std::string>();
    r.message = json.at("message").get<std::string>();
    for (const std::string& name : sweep.collect) {
      const nlohmann::json& f = json.at("figures");
      r.figures.push_back(f.contains(name) && f[name].is_number() ? f[name].get<double>() : kNan);
    }
    r.passed = json.at("passed").get<bool>();
    r.failed_checks = json.at("failed_checks").get<std::vector<std::string>>();
    r.reflexes = json.at("reflexes").get<std::vector<std::string>>();
    r.trajectory_hash = json.at("trajectory_hash").get<std::string>();
    r.wall = json.at("wall_s").get<double>();
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

void WriteSweepResults(const std::string& dir, const Sweep& sweep,
                       const std::vector<std::optional<SweepRunResult>>& results) {
  std::ostringstream csv;
  csv << "index";
  for (const SweepParameter& p : sweep.parameters) csv << "," << CsvField(p.path);
  for (const std::string& f : sweep.collect) csv << "," << f;
  csv << ",passed,failed_checks,reflexes,trajectory_hash,status,wall_s\n";
  std::vector<std::vector<std::string>> values;  // of the runs with a result
  std::vector<const SweepRunResult*> done;
  long passed = 0;
  std::map<std::string, long> statuses;
  for (const auto& r : results) {
    if (!r) continue;
    const std::vector<std::string> v = SweepRunValues(sweep, r->index);
    csv << r->index;
    for (const std::string& value : v) csv << "," << CsvField(value);
    for (const double f : r->figures) csv << "," << Exact(f);
    std::string reflexes;
    for (const std::string& name : r->reflexes) reflexes += (reflexes.empty() ? "" : ";") + name;
    std::string checks;
    for (const std::string& name : r->failed_checks) checks += (checks.empty() ? "" : ";") + name;
    csv << "," << (r->passed ? "true" : "false") << "," << checks << "," << reflexes << ","
        << r->trajectory_hash << "," << r->status << "," << Exact(r->wall) << "\n";
    values.push_back(v);
    done.push_back(&*r);
    passed += r->passed;
    ++statuses[r->status];
  }
  WriteAtomically((fs::path(dir) / "results.csv").string(), csv.str());

  nlohmann::json summary;
  summary["sweep"] = sweep.source_path;
  summary["base"] = sweep.base_path;
  summary["runs"] = results.size();
  summary["runs_with_result"] = done.size();
  summary["passed"] = passed;
  summary["failed"] = static_cast<long>(done.size()) - passed;
  summary["pass_rate"] = done.empty() ? 0.0 : static_cast<double>(passed) / done.size();
  summary["status"] = statuses;
  nlohmann::json missing = nlohmann::json::array();
  for (std::size_t i = 0; i < results.size() && missing.size() < 100; ++i) {
    if (!results[i]) missing.push_back(i);
  }
  summary["runs_without_result"] = missing;
  // The worst runs of each collected figure (largest values).
  nlohmann::json worst = nlohmann::json::object();
  for (std::size_t f = 0; f < sweep.collect.size(); ++f) {
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < done.size(); ++k) {
      if (!std::isnan(done[k]->figures[f])) order.push_back(k);
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return done[a]->figures[f] > done[b]->figures[f] ||
             (done[a]->figures[f] == done[b]->figures[f] && done[a]->index < done[b]->index);
    });
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k = 0; k < order.size() && k < kWorstRuns; ++k) {
      nlohmann::json run = {{"index", done[order[k]]->index},
                            {"value", done[order[k]]->figures[f]},
                            {"passed", done[order[k]]->passed}};
      for (std::size_t p = 0; p < sweep.parameters.size(); ++p) {
        run["values"][sweep.parameters[p].path] = values[order[k]][p];
      }
      list.push_back(run);
    }
    worst[sweep.collect[f]] = list;
  }
  summary["worst_runs"] = worst;
  nlohmann::json failed_runs = nlohmann::json::array();
  for (const SweepRunResult* r : done) {
    if (r->status != "ok" && failed_runs.size() < 20) {
      failed_runs.push_back({{"index", r->index}, {"status", r->status}, {"message", r->message}});
    }
  }
  summary["runs_not_completed"] = failed_runs;
  // Per parameter: each value (or bin) with its runs, pass rate and the figures' mean and largest.
  nlohmann::json parameters = nlohmann::json::object();
  if (!done.empty()) {
    for (std::size_t p = 0; p < sweep.parameters.size(); ++p) {
      const AxisMap axis = MapAxis(sweep, p, values);
      nlohmann::json rows = nlohmann::json::array();
      for (std::size_t c = 0; c < axis.labels.size(); ++c) {
        long runs = 0, ok = 0;
        std::vector<double> sum(sweep.collect.size(), 0.0), max(sweep.collect.size(), -INFINITY);
        std::vector<long> n(sweep.collect.size(), 0);
        for (std::size_t k = 0; k < done.size(); ++k) {
          if (axis.of_run[k] != static_cast<int>(c)) continue;
          ++runs;
          ok += done[k]->passed;
          for (std::size_t f = 0; f < sweep.collect.size(); ++f) {
            const double v = done[k]->figures[f];
            if (std::isnan(v)) continue;
            sum[f] += v;
            max[f] = std::max(max[f], v);
            ++n[f];
          }
        }
        if (runs == 0) continue;
        nlohmann::json row = {{"value", axis.labels[c]},
                              {"runs", runs},
                              {"pass_rate", static_cast<double>(ok) / runs}};
        for (std::size_t f = 0; f < sweep.collect.size(); ++f) {
          if (n[f] == 0) continue;
          row[sweep.collect[f]] = {{"mean", sum[f] / n[f]}, {"max", max[f]}};
        }
        rows.push_back(row);
      }
      parameters[sweep.parameters[p].path] = rows;
    }
  }
  summary["parameters"] = parameters;
  WriteAtomically((fs::path(dir) / "summary.json").string(), summary.dump(2) + "\n");
}

std::vector<std::string> DrawSweepFigures(
    const std::string& dir, const Sweep& sweep,
    const std::vector<std::optional<SweepRunResult>>& results) {
  std::vector<std::vector<std::string>> values;
  std::vector<const SweepRunResult*> done;
  for (const auto& r : results) {
    if (!r || r->status != "ok") continue;
    values.push_back(SweepRunValues(sweep, r->index));
    done.push_back(&*r);
  }
  std::vector<std::string> drawn;
  if (done.empty() || sweep.figures.empty()) return drawn;
  const fs::path fig_dir = fs::path(dir) / "figures";
  std::error_code ec;
  fs::create_directories(fig_dir, ec);
  if (ec) throw OutputError(fig_dir.string() + ": cannot create (" + ec.message() + ")");
  for (const SweepFigure& fig : sweep.figures) {
    const std::size_t fx = ParameterIndex(sweep, fig.x);
    const std::size_t fy = fig.y.empty() ? sweep.parameters.size() : ParameterIndex(sweep, fig.y);
    const std::size_t fb = fig.by.empty() ? sweep.parameters.size() : ParameterIndex(sweep, fig.by);
    const std::size_t figure_index =
        fig.kind == SweepFigure::Kind::kPass
            ? 0
            : static_cast<std::size_t>(
                  std::find(sweep.collect.begin(), sweep.collect.end(), fig.figure) -
                  sweep.collect.begin());
    const AxisMap ax = MapAxis(sweep, fx, values);
    const AxisMap ay = fy < sweep.parameters.size() ? MapAxis(sweep, fy, values) : AxisMap{};
    AxisMap ab;
    if (fb < sweep.parameters.size()) {
      ab = MapAxis(sweep, fb, values);
    } else {
      ab.labels = {""};
      ab.of_run.assign(done.size(), 0);
    }
    const char* kind_name = fig.kind == SweepFigure::Kind::kHeatMap ? "heatmap"
                            : fig.kind == SweepFigure::Kind::kPass  ? "pass"
                                                                    : "line";
    std::string stem = std::string(kind_name) + (fig.figure.empty() ? "" : "_" + fig.figure) + "_" +
                       FileWord(fig.x) + (fig.y.empty() ? "" : "_" + FileWord(fig.y)) +
                       (fig.by.empty() ? "" : "_by_" + FileWord(fig.by));
    std::ostringstream data, gp;
    const std::string what =
        fig.kind == SweepFigure::Kind::kPass ? std::string("pass rate") : fig.figure;
    gp << "set terminal pngcairo noenhanced size "
       << (ab.labels.size() > 1 ? 560 * ab.labels.size() : 800)
       << ",560 font 'sans,10'\nset output '" << stem << ".png'\n";
    if (ab.labels.size() > 1) {
      gp << "set multiplot layout 1," << ab.labels.size() << " title "
         << GnuplotString(what + " (" +
                          (fig.kind == SweepFigure::Kind::kLine
                               ? std::string("largest")
                               : std::string("largest over the other parameters")) +
                          ")")
         << "\n";
    }
    for (std::size_t b = 0; b < ab.labels.size(); ++b) {
      const std::string title = ab.labels.size() > 1 ? fig.by + " = " + ab.labels[b] : what;
      if (fig.kind == SweepFigure::Kind::kLine) {
        // The largest value at each x (over the runs that differ in other parameters).
        const bool numeric = !std::isnan(ax.positions.empty() ? kNan : ax.positions[0]);
        std::vector<double> worst(ax.labels.size(), kNan);
        for (std::size_t k = 0; k < done.size(); ++k) {
          if (ab.of_run[k] != static_cast<int>(b)) continue;
          const double v = done[k]->figures[figure_index];
          double& w = worst[ax.of_run[k]];
          if (!std::isnan(v)) w = std::isnan(w) ? v : std::max(w, v);
        }
        data.str("");
        for (std::size_t c = 0; c < ax.labels.size(); ++c) {
          if (std::isnan(worst[c])) continue;
          data << (numeric ? Exact(ax.positions[c]) : std::to_string(c)) << " " << Exact(worst[c])
               << "\n";
        }
        const std::string block = "$line" + std::to_string(b);
        gp << block << " << EOD\n" << data.str() << "EOD\n";
        gp << "set title " << GnuplotString(title) << "\nset grid\nset xlabel "
           << GnuplotString(fig.x) << "\nset ylabel " << GnuplotString(fig.figure) << "\n";
        if (!numeric) gp << "set xtics " << Tics(ax) << "\n";
        gp << "plot " << block << " using 1:2 with linespoints lw 2 pt 7 notitle\n";
        continue;
      }
      // A heat map: each cell the largest figure (or the pass rate) of its runs.
      std::vector<double> cell(ax.labels.size() * ay.labels.size(), kNan);
      std::vector<long> runs(cell.size(), 0), ok(cell.size(), 0);
      for (std::size_t k = 0; k < done.size(); ++k) {
        if (ab.of_run[k] != static_cast<int>(b)) continue;
        const std::size_t c = ay.of_run[k] * ax.labels.size() + ax.of_run[k];
        ++runs[c];
        ok[c] += done[k]->passed;
        if (fig.kind == SweepFigure::Kind::kHeatMap) {
          const double v = done[k]->figures[figure_index];
          if (!std::isnan(v)) cell[c] = std::isnan(cell[c]) ? v : std::max(cell[c], v);
        }
      }
      data.str("");
      for (std::size_t yi = 0; yi < ay.labels.size(); ++yi) {
        for (std::size_t xi = 0; xi < ax.labels.size(); ++xi) {
          const std::size_t c = yi * ax.labels.size() + xi;
          const double v = fig.kind == SweepFigure::Kind::kPass
                               ? (runs[c] ? static_cast<double>(ok[c]) / runs[c] : kNan)
                               : cell[c];
          data << xi << " " << yi << " " << (std::isnan(v) ? std::string("NaN") : Exact(v)) << "\n";
        }
        data << "\n";
      }
      const std::string block = "$map" + std::to_string(b);
      gp << block << " << EOD\n" << data.str() << "EOD\n";
      gp << "set title " << GnuplotString(title) << "\nunset grid\nset xlabel "
         << GnuplotString(fig.x) << "\nset ylabel " << GnuplotString(fig.y) << "\nset xtics "
         << Tics(ax) << " rotate by 45 right\nset ytics " << Tics(ay)
         << "\nset xrange [-0.5:" << ax.labels.size() - 0.5
         << "]\nset yrange [-0.5:" << ay.labels.size() - 0.5 << "]\n";
      if (fig.kind == SweepFigure::Kind::kPass) {
        gp << "set cbrange [0:1]\nset palette defined (0 '#d7301f', 0.5 '#fdd49e', 1 '#1a9850')\n"
           << "set cblabel 'pass rate'\n";
      } else {
        gp << "set autoscale cb\nset palette rgbformulae 21,22,23\nset cblabel "
           << GnuplotString(fig.figure) << "\n";
      }
      if (ab.labels.size() > 1) gp << "unset cblabel\n";  // the page's title names it

      gp << "plot " << block << " using 1:2:3 with image notitle\n";
    }
    if (ab.labels.size() > 1) gp << "unset multiplot\n";
    const fs::path script = fig_dir / (stem + ".gp");
    WriteAtomically(script.string(), gp.str());
    const std::string command = "cd " + ShQuote(fig_dir.string()) + " && gnuplot " +
                                ShQuote(stem + ".gp") + " > " + ShQuote(stem + ".log") + " 2>&1";
    if (std::system(command.c_str()) != 0) {
      throw std::runtime_error("gnuplot failed on " + script.string() + " (see " +
                               (fig_dir / (stem + ".log")).string() + ")");
    }
    fs::remove(fig_dir / (stem + ".log"), ec);
    drawn.push_back((fig_dir / (stem + ".png")).string());
  }
  return drawn;
}

}  // namespace hrisim::hri
