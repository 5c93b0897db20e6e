// Figures of a run like the paper's figures 2 to 4: time histories of DIR/log.csv (README, "Run
// outputs"; docs/DESIGN.md, "Figures") as PNG, SVG and PDF, drawn with gnuplot into DIR/figures/.
#pragma once

#include <string>
#include <vector>

namespace hrisim::hri {

/// Which task rows were constrained, to label the plots (x, y, z position rows; orientation).
struct FigureOptions {
  bool position_rows[3] = {true, true, false};
  std::string title;
};

/// Reads DIR/log.csv and writes its time histories into DIR/figures/ with gnuplot, each figure as
/// PNG (pngcairo), SVG (svg) and PDF (pdfcairo); returns the 15 files written: position_error,
/// orientation_error, joint_error, observer, push_force in that order, as .png, then .svg, then
/// .pdf. The gnuplot script, with the subsampled data it plots inline, stays in
/// DIR/figures/figures.gp so the figures can be redrawn by hand.
///
/// Columns are looked up by header name. Push intervals (|push force| > 0) are shaded in light grey
/// and contact intervals (contact != 0) in light orange on every figure. Labels are enhanced text
/// (real subscripts); options.title is shown literally.
///
/// Throws std::runtime_error with a clear message when log.csv is missing or malformed (a missing
/// column, a row with the wrong number of fields, a value that is not a number, no data rows),
/// gnuplot lacks one of the three terminals (the message names it; no figure is drawn) or gnuplot
/// fails; the message names the file and, where it applies, the line and column. A figure that
/// cannot be written for want of space (or another write error) throws hri::OutputError
/// (recorder.h, a std::runtime_error) naming the reason ("No space left on device").
std::vector<std::string> WriteFigures(const std::string& run_dir, const FigureOptions& options);

/// `text` in single quotes for sh ('\'' for a quote), safe to paste into a command line.
std::string ShellQuote(const std::string& text);

}  // namespace hrisim::hri
