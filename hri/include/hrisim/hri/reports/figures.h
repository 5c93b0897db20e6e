// Figures of a run like the paper's figures 2 to 4: PNG time histories of DIR/log.csv (README,
// "Run outputs"), drawn with gnuplot into DIR/figures/.
#pragma once

#include <string>
#include <vector>

namespace hrisim::hri {

/// Which task rows were constrained, to label the plots (x, y, z position rows; orientation).
struct FigureOptions {
  bool position_rows[3] = {true, true, false};
  std::string title;
};

/// Reads DIR/log.csv and writes PNG time histories into DIR/figures/ with gnuplot; returns the
/// files written (the PNG paths, in this order: position_error.png, orientation_error.png,
/// joint_error.png, observer.png, push_force.png). The gnuplot script, with the subsampled data it
/// plots inline, stays in DIR/figures/figures.gp so the figures can be redrawn by hand.
///
/// Columns are looked up by header name. Push intervals (|push force| > 0) are shaded in light grey
/// and contact intervals (contact != 0) in light orange on every figure.
///
/// Throws std::runtime_error with a clear message when log.csv is missing or malformed (a missing
/// column, a row with the wrong number of fields, a value that is not a number, no data rows) or
/// gnuplot fails; the message names the file and, where it applies, the line and column. A figure
/// that cannot be written for want of space (or another write error) throws hri::OutputError
/// (recorder.h, a std::runtime_error) naming the reason ("No space left on device").
std::vector<std::string> WriteFigures(const std::string& run_dir, const FigureOptions& options);

}  // namespace hrisim::hri
