// Figures of a run (the paper's figures 2 to 4) with gnuplot. log.csv is read once in C++: the
// columns are found by header name, the push and contact intervals are computed on every row, and
// the plotted columns, subsampled to at most kMaxPoints rows and converted to the plotted units,
// are written inline into DIR/figures/figures.gp as a datablock, so gnuplot parses the data once.
#include "hrisim/hri/reports/figures.h"

#include <sys/statvfs.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "hrisim/hri/reports/recorder.h"

namespace hrisim::hri {
namespace {

namespace fs = std::filesystem;

constexpr int kJoints = 7;
// At most this many rows per curve reach gnuplot.
constexpr std::size_t kMaxPoints = 5000;
constexpr const char* kPushColor = "#d9d9d9";
constexpr const char* kContactColor = "#f5b971";
// The push figure's |F| band, drawn behind the force components.
constexpr const char* kForceNormColor = "#a8a8a8";

[[noreturn]] void Fail(const std::string& what) {
  throw std::runtime_error("WriteFigures: " + what);
}

// Whether the file system holding `dir` has no block left for an ordinary user.
bool DiskFull(const fs::path& dir) {
  struct statvfs st {};
  return statvfs(dir.c_str(), &st) == 0 && st.f_bavail == 0;
}

// A figure file could not be written: OutputError with the reason (errno, else a full disk).
[[noreturn]] void FailWrite(const std::string& what, const fs::path& dir, int error) {
  const char* reason = DiskFull(dir) ? std::strerror(ENOSPC)
                       : error != 0  ? std::strerror(error)
                                     : "write error";
  throw OutputError("WriteFigures: " + what + ": " + reason);
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"')) {
    s.remove_prefix(1);
  }
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '"')) {
    s.remove_suffix(1);
  }
  return s;
}

void Split(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(Trim(line.substr(start)));
      return;
    }
    fields.push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

bool ParseDouble(std::string_view s, double& value) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

// The columns the figures need, in the order of Log::columns.
std::vector<std::string> RequiredColumns() {
  std::vector<std::string> names = {"t", "e_p_x", "e_p_y", "e_p_z", "e_o_geodesic"};
  for (const char* prefix : {"e_q", "gamma", "tau_ext"}) {
    for (int j = 1; j <= kJoints; ++j) names.push_back(prefix + std::to_string(j));
  }
  for (const char* name : {"push_fx", "push_fy", "push_fz", "contact"}) names.push_back(name);
  return names;
}

// Indices into Log::columns.
constexpr int kT = 0;
constexpr int kEp = 1;      // e_p_x, e_p_y, e_p_z
constexpr int kEo = 4;      // e_o_geodesic
constexpr int kEq = 5;      // e_q1..e_q7
constexpr int kGamma = 12;  // gamma1..gamma7
constexpr int kTauExt = 19;
constexpr int kPush = 26;  // push_fx, push_fy, push_fz
constexpr int kContact = 29;

struct Log {
  std::vector<std::vector<double>> columns;  // one per RequiredColumns() entry
  std::size_t rows() const { return columns[kT].size(); }
};

Log ReadLog(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) Fail(path.string() + ": no such file (is this a run dir?)");
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path.string() + ": cannot be opened");

  std::string line;
  if (!std::getline(in, line) || Trim(line).empty()) {
    Fail(path.string() + ": empty file, expected a header row");
  }
  std::vector<std::string_view> fields;
  Split(line, fields);
  std::map<std::string, std::size_t, std::less<>> index;
  for (std::size_t i = 0; i < fields.size(); ++i) index.emplace(std::string(fields[i]), i);
  const std::size_t width = fields.size();

  const std::vector<std::string> names = RequiredColumns();
  std::vector<std::size_t> where;
  std::vector<std::string> missing;
  for (const std::string& name : names) {
    const auto it = index.find(name);
    if (it == index.end()) {
      missing.push_back(name);
    } else {
      where.push_back(it->second);
    }
  }
  if (!missing.empty()) {
    std::string list;
    for (const std::string& name : missing) list += (list.empty() ? "'" : ", '") + name + "'";
    Fail(path.string() + ": missing column" + (missing.size() > 1 ? "s " : " ") + list +
         " in the header row");
  }

  Log log;
  log.columns.resize(names.size());
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (Trim(line).empty()) continue;
    Split(line, fields);
    if (fields.size() != width) {
      Fail(path.string() + " line " + std::to_string(line_no) + ": " +
           std::to_string(fields.size()) + " fields, the header has " + std::to_string(width));
    }
    for (std::size_t k = 0; k < names.size(); ++k) {
      double value = 0.0;
      if (!ParseDouble(fields[where[k]], value)) {
        Fail(path.string() + " line " + std::to_string(line_no) + ", column '" + names[k] + "': '" +
             std::string(fields[where[k]]) + "' is not a number");
      }
      if (k == kT && !std::isfinite(value)) {
        Fail(path.string() + " line " + std::to_string(line_no) + ", column 't': not finite");
      }
      log.columns[k].push_back(value);
    }
  }
  if (log.rows() == 0) Fail(path.string() + ": no data rows after the header");
  return log;
}

struct Interval {
  double begin;
  double end;
};

// The spans where active[i] holds: from the first active row's t to the t of the row after the
// last active one (or the last row). Spans closer than merge_gap are merged.
std::vector<Interval> Intervals(const std::vector<double>& t, const std::vector<bool>& active,
                                double merge_gap) {
  std::vector<Interval> spans;
  const std::size_t n = t.size();
  std::size_t i = 0;
  while (i < n) {
    if (!active[i]) {
      ++i;
      continue;
    }
    const std::size_t first = i;
    while (i < n && active[i]) ++i;
    const Interval span{t[first], i < n ? t[i] : t[n - 1]};
    if (!spans.empty() && span.begin - spans.back().end <= merge_gap) {
      spans.back().end = std::max(spans.back().end, span.end);
    } else {
      spans.push_back(span);
    }
  }
  return spans;
}

// A gnuplot string literal: single quotes, no escapes but '' for '.
std::string GpQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

void AppendNumber(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "NaN";
    return;
  }
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 7);
  out.append(buf, ec == std::errc() ? end : buf);
}

std::string Num(double v) {
  std::string s;
  AppendNumber(s, v);
  return s;
}

// The datablock columns (1-based, as gnuplot counts them).
constexpr int kDT = 1;
constexpr int kDEp = 2;       // mm, x y z
constexpr int kDEo = 5;       // deg
constexpr int kDEq = 6;       // rad, 7 joints
constexpr int kDEqNorm = 13;  // rad
constexpr int kDGamma = 14;   // N m
constexpr int kDMinusTau = 21;
constexpr int kDObsErr = 28;  // |gamma + tau_ext|, N m
constexpr int kDPush = 29;    // N, x y z
constexpr int kDPushNorm = 32;

std::string DataBlock(const Log& log) {
  const std::size_t n = log.rows();
  const std::size_t stride = (n + kMaxPoints - 1) / kMaxPoints;
  std::string out = "$D << EOD\n";
  out.reserve(out.size() + (n / stride + 2) * 32 * 11);
  auto row = [&](std::size_t i) {
    const auto& c = log.columns;
    auto put = [&](double v) {
      AppendNumber(out, v);
      out += ' ';
    };
    put(c[kT][i]);
    for (int a = 0; a < 3; ++a) put(1000.0 * c[kEp + a][i]);
    put(c[kEo][i] * 180.0 / std::numbers::pi);
    double eq2 = 0.0;
    for (int j = 0; j < kJoints; ++j) {
      put(c[kEq + j][i]);
      eq2 += c[kEq + j][i] * c[kEq + j][i];
    }
    put(std::sqrt(eq2));
    for (int j = 0; j < kJoints; ++j) put(c[kGamma + j][i]);
    double obs2 = 0.0;
    for (int j = 0; j < kJoints; ++j) {
      put(-c[kTauExt + j][i]);
      const double d = c[kGamma + j][i] + c[kTauExt + j][i];
      obs2 += d * d;
    }
    put(std::sqrt(obs2));
    double f2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      put(c[kPush + a][i]);
      f2 += c[kPush + a][i] * c[kPush + a][i];
    }
    AppendNumber(out, std::sqrt(f2));
    out += '\n';
  };
  for (std::size_t i = 0; i < n; i += stride) row(i);
  if ((n - 1) % stride != 0) row(n - 1);
  out += "EOD\n";
  return out;
}

std::string Using(int x, int y) {
  return "$D using " + std::to_string(x) + ":" + std::to_string(y);
}

// One output format: the file extension, the gnuplot terminal that writes it and the size of its
// text (the observer figure's title 2 larger, its keys 2 smaller). pngcairo's points are 4/3 px,
// so the SVG's 14 px text is as large against the figure as the PNG's 11 pt. PNG and SVG are
// sized in pixels; a PDF is kPdfInchPerPixel inch per pixel of theirs: a 1000 x 600 figure is
// 7 in (17.8 cm, a two-column paper's text width) wide, with 9 pt text.
struct Format {
  const char* ext;
  const char* terminal;
  int font;
};
constexpr Format kFormats[] = {{"png", "pngcairo", 11}, {"svg", "svg", 14}, {"pdf", "pdfcairo", 9}};
constexpr double kPdfInchPerPixel = 0.007;

// Sets the terminal and output of one figure, enhanced text (subscripts, escapes) on.
std::string Terminal(const Format& format, int width, int height, const fs::path& output) {
  const bool pdf = std::string_view(format.ext) == "pdf";
  const std::string size =
      pdf ? Num(kPdfInchPerPixel * width) + "in," + Num(kPdfInchPerPixel * height) + "in"
          : std::to_string(width) + "," + std::to_string(height);
  const char* fixed = std::string_view(format.ext) == "svg" ? " fixed" : "";
  return std::string("set terminal ") + format.terminal + " size " + size + fixed +
         " enhanced font 'DejaVu Sans," + std::to_string(format.font) +
         "' linewidth 1.3 background rgb 'white'\nset output " + GpQuote(output.string()) + "\n";
}

// `s` as literal text in an enhanced-mode label: gnuplot's control characters (_ ^ { } @ & ~ \)
// escaped with a backslash, which a single-quoted gnuplot string passes on as it is.
std::string EnhancedLiteral(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c != '\0' && std::strchr("_^{}@&~\\", c) != nullptr) out += '\\';
    out += c;
  }
  return out;
}

// The prefix of a figure's title: the run's title as literal text, then ": ".
std::string TitlePrefix(const FigureOptions& options) {
  return options.title.empty() ? std::string() : EnhancedLiteral(options.title) + ": ";
}

// `what` is enhanced text (q_{d} is q with a subscript d).
std::string Title(const FigureOptions& options, const std::string& what) {
  return "set title " + GpQuote(TitlePrefix(options) + what) + "\n";
}

// Marks an SVG file's whitespace as significant (xml:space="preserve" on the root element):
// gnuplot writes the text around a subscript as separate tspans, and renderers that strip each
// tspan's leading and trailing spaces (librsvg) would otherwise run "e_q = q_d" together.
void PreserveSvgSpaces(const fs::path& svg, const fs::path& dir) {
  std::string text;
  {
    std::ifstream in(svg, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    if (!in) Fail(svg.string() + ": cannot be read back");
    text = all.str();
  }
  const std::size_t root = text.find("<svg");
  const std::size_t root_end = text.find('>', root);
  if (root == std::string::npos || root_end == std::string::npos) {
    Fail(svg.string() + ": gnuplot wrote no <svg> element");
  }
  if (text.substr(root, root_end - root).find("xml:space=") != std::string::npos) return;
  text.insert(root + 4, " xml:space=\"preserve\"");
  std::ofstream out(svg, std::ios::binary | std::ios::trunc);
  errno = 0;
  out << text;
  out.close();
  if (!out) FailWrite(svg.string() + ": cannot be written", dir, errno);
}

}  // namespace

std::vector<std::string> WriteFigures(const std::string& run_dir, const FigureOptions& options) {
  const fs::path dir(run_dir);
  const fs::path log_path = dir / "log.csv";
  const Log log = ReadLog(log_path);
  const std::size_t n = log.rows();
  const std::vector<double>& t = log.columns[kT];

  // Push and contact intervals on every row.
  double t0 = *std::min_element(t.begin(), t.end());
  double t1 = *std::max_element(t.begin(), t.end());
  if (!(t1 > t0)) t1 = t0 + 1.0;
  const double merge_gap = 1e-3 * (t1 - t0);
  std::vector<bool> pushing(n), touching(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double fx = log.columns[kPush][i];
    const double fy = log.columns[kPush + 1][i];
    const double fz = log.columns[kPush + 2][i];
    pushing[i] = std::sqrt(fx * fx + fy * fy + fz * fz) > 0.0;
    touching[i] = log.columns[kContact][i] != 0.0 && !std::isnan(log.columns[kContact][i]);
  }
  const std::vector<Interval> pushes = Intervals(t, pushing, merge_gap);
  const std::vector<Interval> contacts = Intervals(t, touching, merge_gap);

  const fs::path fig_dir = dir / "figures";
  std::error_code ec;
  fs::create_directories(fig_dir, ec);
  if (ec || !fs::is_directory(fig_dir)) {
    Fail(fig_dir.string() + ": cannot create the directory (" + ec.message() + ")");
  }
  const std::vector<std::string> stems = {"position_error", "orientation_error", "joint_error",
                                          "observer", "push_force"};
  // outputs[f * stems.size() + k]: figure k in format f.
  std::vector<std::string> outputs;
  for (const Format& format : kFormats) {
    for (const std::string& stem : stems) {
      outputs.push_back((fig_dir / (stem + "." + format.ext)).string());
      fs::remove(outputs.back(), ec);
    }
  }

  std::ostringstream gp;
  gp << "# Drawn by hrisim::hri::WriteFigures from " << log_path.string() << " (" << n
     << " rows; push intervals grey, contact intervals orange).\n"
     << "# Columns of $D: t(s) e_p_x e_p_y e_p_z (mm) e_o (deg) e_q1..7 |e_q| (rad) gamma1..7\n"
     << "# -tau_ext1..7 |gamma+tau_ext| (N m) push_fx push_fy push_fz |push| (N).\n"
     << "# Every figure is drawn three times: PNG (pngcairo), SVG (svg) and PDF (pdfcairo).\n"
     << "terminals = ' '.GPVAL_TERMINALS.' '\ndo for [name in '";
  for (const Format& format : kFormats) gp << format.terminal << ' ';
  gp << "'] {\n  if (strstrt(terminals, ' '.name.' ') == 0) {\n"
     << "    print 'hrisim: missing terminal '.name\n    exit status 3\n  }\n}\n"
     << DataBlock(log) << "set encoding utf8\n"
     << "set linetype 1 lc rgb '#1f77b4' lw 1\nset linetype 2 lc rgb '#d62728' lw 1\n"
     << "set linetype 3 lc rgb '#2ca02c' lw 1\nset linetype 4 lc rgb '#ff7f0e' lw 1\n"
     << "set linetype 5 lc rgb '#9467bd' lw 1\nset linetype 6 lc rgb '#8c564b' lw 1\n"
     << "set linetype 7 lc rgb '#e377c2' lw 1\nset linetype 8 lc rgb '#17becf' lw 1\n"
     << "set xrange [" << Num(t0) << ":" << Num(t1) << "]\n"
     << "set xlabel 't (s)'\nset grid xtics ytics lc rgb '#b4b4b4' lw 0.6 dt 2\n"
     << "set mxtics\nset mytics\nset format y '%g'\nset border lw 1\nset tics out nomirror\n"
     << "set key top right opaque box lc rgb '#a0a0a0' samplen 2.5 spacing 1.1 width 1\n";
  int object = 1;
  for (const Interval& s : pushes) {
    gp << "set object " << object++ << " rect from " << Num(s.begin) << ", graph 0 to "
       << Num(s.end) << ", graph 1 behind fillcolor rgb '" << kPushColor
       << "' fillstyle solid 1.0 noborder\n";
  }
  for (const Interval& s : contacts) {
    gp << "set object " << object++ << " rect from " << Num(s.begin) << ", graph 0 to "
       << Num(s.end) << ", graph 1 behind fillcolor rgb '" << kContactColor
       << "' fillstyle transparent solid 0.45 noborder\n";
  }
  // Key entries for the shading (a function that is never defined draws only its key sample).
  std::string shade_keys;
  if (!pushes.empty()) {
    shade_keys += ", NaN with boxes fillcolor rgb '" + std::string(kPushColor) +
                  "' fillstyle solid 1.0 noborder title 'push'";
  }
  if (!contacts.empty()) {
    shade_keys += ", NaN with boxes fillcolor rgb '" + std::string(kContactColor) +
                  "' fillstyle transparent solid 0.45 noborder title 'contact'";
  }

  // Labels are enhanced text: e_{p,x} is e with the subscript "p,x"; − is U+2212.
  for (std::size_t f = 0; f < std::size(kFormats); ++f) {
    const Format& format = kFormats[f];
    const auto output = [&](std::size_t k) { return outputs[f * stems.size() + k]; };
    // 1. Planar position error (paper fig. 2a/3a/4a): the constrained rows.
    {
      const char* axis[3] = {"x", "y", "z"};
      std::string rows, curves;
      for (int a = 0; a < 3; ++a) {
        if (!options.position_rows[a]) continue;
        rows += std::string(rows.empty() ? "" : ", ") + axis[a];
        curves += std::string(curves.empty() ? "" : ", ") + Using(kDT, kDEp + a) +
                  " with lines lt " + std::to_string(a + 1) + " lw 1.5 title 'e_{p," + axis[a] +
                  "}'";
      }
      std::string what = "position error, constrained rows " + rows;
      if (curves.empty()) {  // nothing constrained: show all three, say so
        what = "position error (no position row constrained)";
        for (int a = 0; a < 3; ++a) {
          curves += std::string(curves.empty() ? "" : ", ") + Using(kDT, kDEp + a) +
                    " with lines lt " + std::to_string(a + 1) + " lw 1.5 title 'e_{p," + axis[a] +
                    "}'";
        }
      }
      gp << Terminal(format, 1000, 600, output(0)) << Title(options, what)
         << "set ylabel 'position error p_{d} − p (mm)'\nplot " << curves << shade_keys << "\n";
    }
    // 2. Geodesic orientation error.
    gp << Terminal(format, 1000, 600, output(1))
       << Title(options, "orientation error (geodesic distance of R_{d} and R)")
       << "set ylabel 'orientation error e_{o} (deg)'\nplot " << Using(kDT, kDEo)
       << " with lines lt 1 lw 1.5 title 'e_{o}'" << shade_keys << "\n";
    // 3. Joint error, one line per joint and the norm.
    {
      gp << Terminal(format, 1000, 600, output(2))
         << Title(options, "joint error e_{q} = q_{d} − q")
         << "set ylabel 'joint error e_{q} (rad)'\nplot ";
      for (int j = 0; j < kJoints; ++j) {
        gp << Using(kDT, kDEq + j) << " with lines lt " << j + 1 << " lw 1.2 title 'e_{q," << j + 1
           << "}', ";
      }
      gp << Using(kDT, kDEqNorm) << " with lines lc rgb 'black' lw 2.2 title '‖e_{q}‖'"
         << shade_keys << "\n";
    }
    // 4. Observer output against the ground truth, per joint (paper fig. 2d), and the error norm.
    {
      gp << Terminal(format, 1200, 1100, output(3)) << "unset title\n"
         << "set multiplot layout 4,2 rowsfirst title "
         << GpQuote(TitlePrefix(options) +
                    "momentum observer output γ_{i} against the ground truth −τ_{ext,i}")
         << " font '," << format.font + 2 << "'\n"
         << "set key top right opaque box samplen 2 spacing 1.0 font '," << format.font - 2
         << "'\nset lmargin 10\nset rmargin 2\nset tmargin 1.5\nset bmargin 3\n";
      for (int j = 0; j < kJoints; ++j) {
        gp << "set ylabel 'joint " << j + 1 << " (N m)'\n";
        gp << (j == 0 ? "set key\n" : "unset key\n");
        gp << (j >= 6 ? "set xlabel 't (s)'\nset bmargin 4\n" : "set xlabel ''\n");
        gp << "plot " << Using(kDT, kDGamma + j) << " with lines lt 1 lw 1.5 title 'γ_{i}', "
           << Using(kDT, kDMinusTau + j) << " with lines lt 2 lw 1.3 dt 2 title '−τ_{ext,i}'"
           << (j == 0 ? shade_keys : std::string()) << "\n";
      }
      gp << "set key\nset xlabel 't (s)'\nset ylabel '‖γ + τ_{ext}‖ (N m)'\n"
         << "plot " << Using(kDT, kDObsErr)
         << " with lines lc rgb 'black' lw 1.5 title 'observer error'\n"
         << "unset multiplot\n"
         << "set lmargin -1\nset rmargin -1\nset tmargin -1\nset bmargin -1\nset xlabel 't (s)'\n"
         << "set key top right opaque box samplen 2.5 spacing 1.1 width 1 font ''\n";
    }
    // 5. Push force components and magnitude. |F| equals a component during a push along one
    // axis, and a line drawn over another of the same shape hides it. So |F| is a broad light
    // band drawn first and the components thin lines on top of it: where they coincide the
    // component runs along the band's middle and both stay visible (in grey print too, by width).
    // The offsets leave 5 % of room above and below, so the band is not cut by the border where
    // the force is largest or zero.
    {
      gp << Terminal(format, 1000, 600, output(4))
         << Title(options, "applied push force (world frame)")
         << "set ylabel 'push force (N)'\nset offsets 0, 0, graph 0.05, graph 0.05\nplot "
         << Using(kDT, kDPushNorm) << " with lines lc rgb '" << kForceNormColor
         << "' lw 6 title '|F|'";
      const char* axis[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        gp << ", " << Using(kDT, kDPush + a) << " with lines lt " << a + 1 << " lw 1.5 title 'F_{"
           << axis[a] << "}'";
      }
      gp << shade_keys << "\nset offsets 0, 0, 0, 0\nunset output\n";
    }
  }

  const fs::path script = fig_dir / "figures.gp";
  const fs::path gp_log = fig_dir / "gnuplot.log";
  {
    std::ofstream out(script, std::ios::binary | std::ios::trunc);
    errno = 0;
    out << gp.str();
    out.close();
    if (!out) FailWrite(script.string() + ": cannot be written", fig_dir, errno);
  }
  const std::string command =
      "gnuplot " + ShellQuote(script.string()) + " > " + ShellQuote(gp_log.string()) + " 2>&1";
  const int status = std::system(command.c_str());
  std::string messages;
  {
    std::ifstream in(gp_log, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    messages = text.str();
    if (messages.size() > 2000) messages = "..." + messages.substr(messages.size() - 2000);
  }
  if (status == -1) Fail("cannot run gnuplot (" + command + ")");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (DiskFull(fig_dir)) FailWrite("gnuplot could not write the figures", fig_dir, ENOSPC);
    if (code == 127) Fail("gnuplot not found (install gnuplot-nox): " + messages);
    const std::string marker = "hrisim: missing terminal ";
    const std::size_t at = messages.find(marker);
    if (code == 3 && at != std::string::npos) {
      const std::size_t begin = at + marker.size();
      const std::string name =
          messages.substr(begin, messages.find_first_of("\r\n", begin) - begin);
      std::string what;
      for (const Format& format : kFormats) {
        if (name == format.terminal)
          what = ", which draws the " + std::string(format.ext) + " figures";
      }
      Fail("gnuplot has no '" + name + "' terminal" + what +
           "; no figure was drawn (Debian 12's gnuplot-nox has pngcairo, pdfcairo and svg; "
           "scripts/install_deps.sh installs it)");
    }
    Fail("gnuplot failed (exit " + std::to_string(code) + ") on " + script.string() + ": " +
         messages);
  }
  // gnuplot may leave a truncated picture without an error when the disk fills up.
  if (DiskFull(fig_dir)) FailWrite("gnuplot filled the disk writing the figures", fig_dir, ENOSPC);
  for (const std::string& file : outputs) {
    if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) == 0) {
      Fail("gnuplot did not write " + file + " (" + gp_log.string() + ": " + messages + ")");
    }
    if (fs::path(file).extension() == ".svg") PreserveSvgSpaces(file, fig_dir);
  }
  fs::remove(gp_log, ec);
  return outputs;
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace hrisim::hri
