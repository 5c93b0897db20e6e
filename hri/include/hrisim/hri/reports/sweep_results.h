// The runs of a sweep and their outputs (docs/SWEEP.md): one run measured without a log, its
// result in DIR/runs/, and DIR/results.csv, DIR/summary.json and the gnuplot figures.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hrisim/hri/scenarios/sweep.h"

namespace hrisim::hri {

/// What one run of a sweep gave.
struct SweepRunResult {
  long index = 0;
  /// ok (ran to its end), invalid (its scenario was refused), error (the session threw), crashed
  /// (its worker died), timeout (stopped after the sweep's timeout).
  std::string status = "ok";
  std::string message;          ///< why, unless ok
  std::vector<double> figures;  ///< the sweep's collected figures, in its order (NaN: none)
  bool passed = false;          ///< every check of the scenario passed
  std::vector<std::string> failed_checks;  ///< the names of the checks that failed
  std::vector<std::string> reflexes;
  std::string trajectory_hash;
  double wall = 0.0;  ///< s
};

/// Runs run `index` of `sweep` to its end in this process; never throws (a refused scenario or a
/// failed session is a result whose status says so).
SweepRunResult RunSweepRun(const Sweep& sweep, long index);

/// DIR/runs/NNNNNN.json, the file of run `index`'s result.
std::string SweepRunPath(const std::string& dir, long index);
/// Writes a run's result atomically (a temporary file, then a rename); throws OutputError.
void WriteSweepRunResult(const std::string& dir, const Sweep& sweep, const SweepRunResult& result);
/// Reads run `index`'s result, or nothing when it has none (or an unreadable one).
std::optional<SweepRunResult> ReadSweepRunResult(const std::string& dir, const Sweep& sweep,
                                                 long index);

/// Writes DIR/results.csv (a row per run with a result, in index order) and DIR/summary.json
/// (pass rate, the worst runs, per-parameter statistics); throws OutputError.
void WriteSweepResults(const std::string& dir, const Sweep& sweep,
                       const std::vector<std::optional<SweepRunResult>>& results);
/// Draws the sweep's figures with gnuplot into DIR/figures/ (PNG, with each figure's data and
/// script beside it); returns the PNG files drawn. Throws std::runtime_error when gnuplot fails.
std::vector<std::string> DrawSweepFigures(
    const std::string& dir, const Sweep& sweep,
    const std::vector<std::optional<SweepRunResult>>& results);

}  // namespace hrisim::hri
