// WriteFigures: every figure as PNG, SVG and PDF from a synthetic log.csv (10 s at 2 ms, a push
// between 2 and 4 s, contact between 5 and 6 s); the SVG's labels with real subscripts (enhanced
// text: separate tspans, no literal "_{"), the run's title as literal text, the push figure's
// |F| band behind its components, a gnuplot without one of the terminals refused by name, columns
// found by name in any order, and errors that name the file, the column or the line. Set
// HRISIM_KEEP_FIGURES=1 to keep the output under the temp dir.
#include "hrisim/hri/reports/figures.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace {

namespace fs = std::filesystem;
using hrisim::hri::FigureOptions;
using hrisim::hri::WriteFigures;

std::vector<std::string> Header() {
  std::vector<std::string> h = {"t"};
  for (const char* prefix : {"q", "dq", "qd", "tau"}) {
    for (int j = 1; j <= 7; ++j) h.push_back(prefix + std::to_string(j));
  }
  for (const char* name : {"p_x", "p_y", "p_z", "pd_x", "pd_y", "pd_z", "quat_w", "quat_x",
                           "quat_y", "quat_z", "e_p_x", "e_p_y", "e_p_z", "e_o_geodesic"}) {
    h.push_back(name);
  }
  for (const char* prefix : {"e_q", "gamma", "tau_ext"}) {
    for (int j = 1; j <= 7; ++j) h.push_back(prefix + std::to_string(j));
  }
  for (const char* name : {"push_fx", "push_fy", "push_fz", "contact"}) h.push_back(name);
  return h;
}

// The value of column `name` at time t: sines, a push of 2 to 4 s (in the x-y plane, or with
// along_z 12 N up, so that |F| equals F_z), contact from 5 to 6 s.
double Value(const std::string& name, double t, bool along_z) {
  const bool push = t >= 2.0 && t < 4.0;
  const bool contact = t >= 5.0 && t < 6.0;
  if (name == "t") return t;
  if (name == "contact") return contact ? 1.0 : 0.0;
  if (name == "push_fx") {
    return push && !along_z ? 15.0 * std::sin(1.5707963267948966 * (t - 2.0)) : 0.0;
  }
  if (name == "push_fy") return push && !along_z ? -8.0 : 0.0;
  if (name == "push_fz") return push && along_z ? 12.0 : 0.0;
  // The tool error grows during the push and decays after it.
  const double bump = t < 2.0 ? 0.0 : (t < 4.0 ? (t - 2.0) / 2.0 : std::exp(-3.0 * (t - 4.0)));
  if (name == "e_p_x") return 0.004 * bump + 2e-4 * std::sin(3.0 * t);
  if (name == "e_p_y") return -0.0025 * bump + 1e-4 * std::cos(5.0 * t);
  if (name == "e_p_z") return 1e-5 * std::sin(t);
  if (name == "e_o_geodesic") return 0.01 * bump + 0.001 * std::fabs(std::sin(t));
  for (int j = 1; j <= 7; ++j) {
    const std::string s = std::to_string(j);
    const double tau_ext = push ? -3.0 * std::sin(0.5 * j + t) - j : (contact ? 2.0 : 0.0);
    if (name == "e_q" + s) return 0.02 * bump * std::sin(j + 0.3 * t);
    if (name == "tau_ext" + s) return tau_ext;
    // The observer lags the ground truth: gamma tends to -tau_ext.
    if (name == "gamma" + s) return -tau_ext * (1.0 - std::exp(-20.0 * std::fmod(t, 1.0)));
  }
  return 0.1 * std::sin(t + static_cast<double>(name.size()));
}

// Writes DIR/log.csv with `columns` in that order, 10 s at 2 ms.
void WriteLog(const fs::path& dir, const std::vector<std::string>& columns, bool along_z = false) {
  fs::create_directories(dir);
  std::ofstream out(dir / "log.csv");
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (int k = 0; k <= 5000; ++k) {
    const double t = 0.002 * k;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      out << (i ? "," : "") << Value(columns[i], t, along_z);
    }
    out << "\n";
  }
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Whether `xml` is one <svg> element with properly nested tags: every <name ...> closed by
// </name> in order, <name .../> closing itself; the prolog (<?...?>, <!...>) and comments skipped.
// Returns "" or what is wrong.
std::string CheckSvgNesting(const std::string& xml) {
  std::vector<std::string> open;
  int roots = 0;
  std::size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = xml.find("-->", i);
      if (i == std::string::npos) return "an unterminated comment";
      continue;
    }
    const std::size_t end = xml.find('>', i);
    if (end == std::string::npos) return "an unterminated tag at " + std::to_string(i);
    const std::string tag = xml.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1, tag.find_first_of(" \t\r\n", 1) - 1);
      if (open.empty() || open.back() != name) {
        return "</" + name + "> closes <" + (open.empty() ? std::string("nothing") : open.back()) +
               ">";
      }
      open.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \t\r\n/"));
    if (open.empty()) {
      if (name != "svg") return "the root element is <" + name + ">, not <svg>";
      ++roots;
    }
    if (tag.back() != '/') open.push_back(name);
  }
  if (!open.empty()) return "<" + open.back() + "> is not closed";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

// One piece of SVG text: its characters (entities decoded) and its baseline shift (dy, px; a
// subscript is shifted down, dy > 0).
struct Tspan {
  std::string text;
  double dy = 0.0;
};

// The text between `open` (from position `at`) and `close`, or npos when there is none; `at`
// moves past `close`.
std::size_t Between(const std::string& s, std::size_t& at, const std::string& open,
                    const std::string& close, std::string& out) {
  const std::size_t begin = s.find(open, at);
  if (begin == std::string::npos) return std::string::npos;
  const std::size_t end = s.find(close, begin + open.size());
  if (end == std::string::npos) return std::string::npos;
  out = s.substr(begin + open.size(), end - begin - open.size());
  at = end + close.size();
  return begin;
}

// The number after `key` in `s` (0 when there is none).
double NumberAfter(const std::string& s, const std::string& key) {
  const std::size_t at = s.find(key);
  return at == std::string::npos ? 0.0 : std::strtod(s.c_str() + at + key.size(), nullptr);
}

std::vector<Tspan> Tspans(const std::string& svg) {
  std::vector<Tspan> out;
  std::string inner;
  for (std::size_t at = 0; Between(svg, at, "<tspan", "</tspan>", inner) != std::string::npos;) {
    const std::size_t gt = inner.find('>');
    Tspan t;
    t.text = inner.substr(gt + 1);
    for (const auto& [entity, c] : {std::pair<std::string, std::string>{"&lt;", "<"},
                                    {"&gt;", ">"},
                                    {"&quot;", "\""},
                                    {"&apos;", "'"},
                                    {"&amp;", "&"}}) {
      for (std::size_t e; (e = t.text.find(entity)) != std::string::npos;) {
        t.text.replace(e, entity.size(), c);
      }
    }
    t.dy = NumberAfter(inner.substr(0, gt), "dy=\"");
    out.push_back(t);
  }
  return out;
}

// Whether some text ending in `base` is followed by the subscript `sub` (a tspan shifted down).
bool HasSubscript(const std::vector<Tspan>& tspans, const std::string& base,
                  const std::string& sub) {
  for (std::size_t i = 0; i + 1 < tspans.size(); ++i) {
    const std::string& text = tspans[i].text;
    if (text.size() >= base.size() &&
        text.compare(text.size() - base.size(), base.size(), base) == 0 && tspans[i + 1].dy > 0.0 &&
        tspans[i + 1].text == sub) {
      return true;
    }
  }
  return false;
}

// One curve of an SVG plot, as gnuplot writes it: <g id="gnuplot_plot_N"><title>..., then a
// group with the line's stroke-width and a path with its colour and points.
struct SvgCurve {
  std::string title;
  std::string colour;  // "rgb(R,G,B)"
  double width = 0.0;  // px
  std::vector<std::pair<double, double>> points;
};

// The curves in drawing order (the first group of each plot: the data, not the key's redraw).
std::vector<SvgCurve> Curves(const std::string& svg) {
  const std::string group = "<g id=\"gnuplot_plot_";
  std::vector<std::size_t> starts;
  for (std::size_t at = svg.find(group); at != std::string::npos; at = svg.find(group, at + 1)) {
    starts.push_back(at);
  }
  std::vector<SvgCurve> curves;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::size_t end = k + 1 < starts.size() ? starts[k + 1] : svg.size();
    const std::string body = svg.substr(starts[k], end - starts[k]);
    SvgCurve curve;
    std::size_t at = 0;
    if (Between(body, at, "<title>", "</title>", curve.title) == std::string::npos) continue;
    // The longest path of the group is the curve (the others are key samples).
    std::string colour;
    for (std::size_t p;
         (p = Between(body, at, "<path stroke='rgb(", ")'", colour)) != std::string::npos;) {
      std::string d;
      if (Between(body, at, "d='", "'", d) == std::string::npos) break;
      std::vector<std::pair<double, double>> points;
      for (std::size_t i = d.find_first_of("ML"); i != std::string::npos;
           i = d.find_first_of("ML", i + 1)) {
        char* next = nullptr;
        const double x = std::strtod(d.c_str() + i + 1, &next);
        const double y = *next == ',' ? std::strtod(next + 1, nullptr) : 0.0;
        points.emplace_back(x, y);
      }
      if (points.size() <= curve.points.size()) continue;
      curve.points = std::move(points);
      colour.erase(std::remove(colour.begin(), colour.end(), ' '), colour.end());
      curve.colour = "rgb(" + colour + ")";
      // The stroke-width of the group around the path: the last one before it.
      const std::size_t w = body.rfind("stroke-width=\"", p);
      curve.width = w == std::string::npos ? 0.0 : NumberAfter(body.substr(w), "stroke-width=\"");
    }
    const bool seen = std::any_of(curves.begin(), curves.end(),
                                  [&](const SvgCurve& c) { return c.title == curve.title; });
    if (!seen) curves.push_back(std::move(curve));
  }
  return curves;
}

const std::vector<std::string> kStems = {"position_error", "orientation_error", "joint_error",
                                         "observer", "push_force"};

class FiguresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("hrisim_figures_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    if (std::getenv("HRISIM_KEEP_FIGURES") == nullptr) fs::remove_all(dir_);
  }
  static bool HaveGnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

  // The message of the runtime_error WriteFigures throws, or "" when it does not throw.
  std::string ErrorOf() {
    try {
      WriteFigures(dir_.string(), FigureOptions{});
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }

  // Every figure in PNG, SVG and PDF, in that order of formats, each a file of its format; the
  // SVGs with their labels as enhanced text.
  void ExpectValidFigures(const std::vector<std::string>& files) {
    const std::vector<std::string> formats = {".png", ".svg", ".pdf"};
    ASSERT_EQ(files.size(), formats.size() * kStems.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
      const fs::path file = files[i];
      EXPECT_EQ(file.filename().string(), kStems[i % kStems.size()] + formats[i / kStems.size()]);
      EXPECT_EQ(file.parent_path(), dir_ / "figures");
      ASSERT_TRUE(fs::is_regular_file(file)) << file;
      EXPECT_GT(fs::file_size(file), 5000u) << file;
      const std::string content = ReadFile(file);
      if (file.extension() == ".png") {
        EXPECT_EQ(content.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << file;
      } else if (file.extension() == ".pdf") {
        EXPECT_EQ(content.substr(0, 5), "%PDF-") << file;
        EXPECT_NE(content.find("%%EOF", content.size() - 16), std::string::npos) << file;
      } else {
        EXPECT_EQ(content.rfind("<?xml", 0), 0u) << file;
        EXPECT_EQ(CheckSvgNesting(content), "") << file;
        // Spaces around a subscript are kept by every renderer.
        EXPECT_NE(content.find("<svg xml:space=\"preserve\""), std::string::npos) << file;
        // No enhanced-text markup left as text, anywhere in the file.
        EXPECT_EQ(content.find("_{"), std::string::npos) << file;
        EXPECT_EQ(content.find("q_d"), std::string::npos) << file;
        for (const Tspan& t : Tspans(content)) {
          EXPECT_EQ(t.text.find_first_of("{}"), std::string::npos) << file << ": " << t.text;
        }
      }
    }
  }

  fs::path dir_;
};

// The subscripts each SVG figure shows: text ending in the first string, then the second as a
// subscript.
const std::vector<std::vector<std::pair<std::string, std::string>>> kSubscripts = {
    {{"e", "p,x"}, {"e", "p,y"}, {"error p", "d"}},
    {{"e", "o"}, {"of R", "d"}},
    {{"error e", "q"}, {" = q", "d"}, {"e", "q,1"}, {"e", "q,7"}, {"‖e", "q"}},
    {{"output γ", "i"}, {"truth −τ", "ext,i"}, {"γ", "i"}, {"−τ", "ext,i"}, {"‖γ + τ", "ext"}},
    {{"F", "x"}, {"F", "y"}, {"F", "z"}},
};

TEST_F(FiguresTest, WritesEveryFigureAsPngSvgAndPdf) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  WriteLog(dir_, Header());
  FigureOptions options;
  options.title = "figures_test (push 2-4 s, contact 5-6 s)";
  const std::vector<std::string> files = WriteFigures(dir_.string(), options);
  ExpectValidFigures(files);
  // The script shades one push and one contact interval, at their times.
  const std::string script = ReadFile(dir_ / "figures" / "figures.gp");
  EXPECT_NE(script.find("set object 1 rect from 2, graph 0 to 4, graph 1"), std::string::npos);
  EXPECT_NE(script.find("set object 2 rect from 5, graph 0 to 6, graph 1"), std::string::npos);
  EXPECT_EQ(script.find("set object 3 "), std::string::npos);
  for (std::size_t k = 0; k < kStems.size(); ++k) {
    const fs::path svg = dir_ / "figures" / (kStems[k] + ".svg");
    const std::vector<Tspan> tspans = Tspans(ReadFile(svg));
    for (const auto& [base, sub] : kSubscripts[k]) {
      EXPECT_TRUE(HasSubscript(tspans, base, sub))
          << svg << ": no '" << base << "' with '" << sub << "' as its subscript";
    }
    // The run's title, underscore included, is literal text: it is the only underscore shown.
    std::size_t underscores = 0, titles = 0;
    for (const Tspan& t : tspans) {
      underscores += std::count(t.text.begin(), t.text.end(), '_');
      titles += t.text.find("figures_test (push 2-4 s, contact 5-6 s): ") != std::string::npos;
    }
    EXPECT_EQ(titles, 1u) << svg;
    EXPECT_EQ(underscores, titles) << svg;
  }
  // The push figure: |F| drawn first as a broad band, the components after it as thin lines.
  const std::vector<SvgCurve> curves = Curves(ReadFile(dir_ / "figures" / "push_force.svg"));
  ASSERT_GE(curves.size(), 4u);
  EXPECT_EQ(curves[0].title, "|F|");
  EXPECT_EQ(curves[1].title, "Fx");
  EXPECT_EQ(curves[2].title, "Fy");
  EXPECT_EQ(curves[3].title, "Fz");
}

// A push along z: |F| equals F_z, and both curves stay visible. The SVG's curves, in drawing
// order: the |F| band (light grey) under F_z, which runs through the band's middle (the same
// points) at a third of its width or less, so that at least a line's width of band shows on each
// side; every curve has its own colour and one point per plotted row.
TEST_F(FiguresTest, PushForceComponentStaysVisibleOnTheForceNorm) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  WriteLog(dir_, Header(), /*along_z=*/true);
  ExpectValidFigures(WriteFigures(dir_.string(), FigureOptions{}));
  const std::vector<SvgCurve> curves = Curves(ReadFile(dir_ / "figures" / "push_force.svg"));
  // |F|, F_x, F_y, F_z, then the shadings' key entries.
  const std::vector<std::string> titles = {"|F|", "Fx", "Fy", "Fz", "push", "contact"};
  ASSERT_EQ(curves.size(), titles.size());
  for (std::size_t i = 0; i < curves.size(); ++i) EXPECT_EQ(curves[i].title, titles[i]);
  const SvgCurve& norm = curves[0];
  const SvgCurve& fz = curves[3];
  EXPECT_EQ(norm.colour, "rgb(168,168,168)");
  for (int a = 1; a <= 3; ++a) {
    // The 5001 logged rows reach gnuplot as every second one (at most 5000 rows a curve).
    EXPECT_EQ(curves[a].points.size(), 2501u) << curves[a].title;
    EXPECT_LE(3.0 * curves[a].width, norm.width) << curves[a].title;
    EXPECT_NE(curves[a].colour, norm.colour) << curves[a].title;
    for (int b = 1; b < a; ++b) EXPECT_NE(curves[a].colour, curves[b].colour);
  }
  // F_z coincides with |F|: the same points (a pixel's rounding apart at most).
  ASSERT_EQ(norm.points.size(), fz.points.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < fz.points.size(); ++i) {
    worst = std::max({worst, std::fabs(fz.points[i].first - norm.points[i].first),
                      std::fabs(fz.points[i].second - norm.points[i].second)});
  }
  EXPECT_LE(worst, 0.011);  // gnuplot writes 2 decimals
  // And the push is drawn: F_z leaves the zero line by 12 N over a good part of the plot.
  double lo = fz.points[0].second, hi = lo;
  for (const auto& p : fz.points) {
    lo = std::min(lo, p.second);
    hi = std::max(hi, p.second);
  }
  EXPECT_GT(hi - lo, 100.0);  // px of a 600 px high figure
}

// The run's title is literal text, whatever characters gnuplot's enhanced mode would take as
// markup (_ ^ { } @ & ~ \).
TEST_F(FiguresTest, TitleIsLiteralText) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  WriteLog(dir_, Header());
  FigureOptions options;
  options.title = "run_1 {x}^2 @a &b ~c \\d 'e'";
  WriteFigures(dir_.string(), options);
  for (const std::string& stem : kStems) {
    const std::vector<Tspan> tspans = Tspans(ReadFile(dir_ / "figures" / (stem + ".svg")));
    const bool found = std::any_of(tspans.begin(), tspans.end(), [&](const Tspan& t) {
      return t.text.rfind(options.title + ": ", 0) == 0;
    });
    EXPECT_TRUE(found) << stem << ".svg has no title beginning '" << options.title << ": '";
  }
}

// A gnuplot without one of the three terminals (here: its list without pdfcairo) is refused with
// the terminal's name, and no figure in any format is left.
TEST_F(FiguresTest, MissingTerminalIsAnErrorNamingIt) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  WriteLog(dir_, Header());
  // An earlier run's figures are removed too.
  ExpectValidFigures(WriteFigures(dir_.string(), FigureOptions{}));
  std::string real;
  {
    FILE* which = ::popen("command -v gnuplot", "r");
    ASSERT_NE(which, nullptr);
    char buf[4096] = {};
    if (std::fgets(buf, sizeof buf, which) != nullptr) real = buf;
    ::pclose(which);
    while (!real.empty() && (real.back() == '\n' || real.back() == '\r')) real.pop_back();
  }
  ASSERT_FALSE(real.empty());
  // A gnuplot on PATH whose terminal list lacks pdfcairo: the script with GPVAL_TERMINALS
  // replaced, run by the real one.
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  {
    std::ofstream fake(bin / "gnuplot");
    fake << "#!/bin/sh\nsed \"s/GPVAL_TERMINALS/'png pngcairo svg epscairo'/\" \"$1\" > "
            "\"$1.edited\""
         << " && exec '" << real << "' \"$1.edited\"\n";
  }
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (bin.string() + ":" + path).c_str(), 1);
  const std::string message = ErrorOf();
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_NE(message.find("no 'pdfcairo' terminal"), std::string::npos) << message;
  EXPECT_NE(message.find("pdf figures"), std::string::npos) << message;
  for (const char* ext : {".png", ".svg", ".pdf"}) {
    for (const std::string& stem : kStems) {
      EXPECT_FALSE(fs::exists(dir_ / "figures" / (stem + ext))) << stem << ext;
    }
  }
}

TEST_F(FiguresTest, FindsColumnsByNameInAnyOrder) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  std::vector<std::string> columns = Header();
  std::reverse(columns.begin(), columns.end());
  columns.push_back("extra_column");
  WriteLog(dir_, columns);
  FigureOptions options;
  options.position_rows[2] = true;
  ExpectValidFigures(WriteFigures(dir_.string(), options));
}

TEST_F(FiguresTest, MissingLogIsAnErrorNamingTheFile) {
  fs::create_directories(dir_);
  const std::string message = ErrorOf();
  EXPECT_NE(message.find((dir_ / "log.csv").string()), std::string::npos) << message;
}

TEST_F(FiguresTest, MissingColumnIsAnErrorNamingIt) {
  std::vector<std::string> columns = Header();
  columns.erase(std::find(columns.begin(), columns.end(), "gamma3"));
  WriteLog(dir_, columns);
  const std::string message = ErrorOf();
  EXPECT_NE(message.find("log.csv"), std::string::npos) << message;
  EXPECT_NE(message.find("'gamma3'"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir_ / "figures" / "position_error.png"));
}

TEST_F(FiguresTest, MalformedRowsAreErrorsNamingTheLine) {
  WriteLog(dir_, Header());
  {
    std::ofstream out(dir_ / "log.csv", std::ios::app);
    out << "10.002,1,2,3\n";
  }
  std::string message = ErrorOf();
  EXPECT_NE(message.find("log.csv line 5003"), std::string::npos) << message;

  const std::vector<std::string> columns = Header();
  std::ofstream out(dir_ / "log.csv", std::ios::trunc);
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    out << (i ? "," : "") << (columns[i] == "e_o_geodesic" ? "abc" : "0");
  }
  out << "\n";
  out.close();
  message = ErrorOf();
  EXPECT_NE(message.find("line 2, column 'e_o_geodesic'"), std::string::npos) << message;

  std::ofstream(dir_ / "log.csv", std::ios::trunc) << "t,e_p_x\n";
  EXPECT_NE(ErrorOf().find("log.csv"), std::string::npos);
}

TEST_F(FiguresTest, EmptyLogIsAnError) {
  const std::vector<std::string> columns = Header();
  fs::create_directories(dir_);
  std::ofstream out(dir_ / "log.csv");
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  out.close();
  EXPECT_NE(ErrorOf().find("no data rows"), std::string::npos);
}

}  // namespace
