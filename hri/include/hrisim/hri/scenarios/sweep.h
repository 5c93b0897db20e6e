// The sweep file (YAML, docs/SWEEP.md): a base scenario, parameters by key path and how they vary,
// expanded into runs whose scenarios each pass the scenario loader's validation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hrisim/hri/scenarios/scenario.h"

namespace hrisim::hri {

/// One varied key of a sweep.
struct SweepParameter {
  enum class Kind { kValues, kUniform, kNormal, kChoice };
  std::string path;  ///< key path into the scenario (`pushes[0].force[2]`)
  Kind kind = Kind::kValues;
  std::vector<std::string> values;  ///< each value as YAML text (kValues, kChoice)
  double a = 0.0, b = 0.0;          ///< uniform: low, high; normal: mean, sd
  std::string group;  ///< parameters of one group vary together (same index), "" for none
};

/// A figure of the sweep (gnuplot): a heat map or pass rate over two parameters, or a figure
/// against one parameter; `by` splits it by a third parameter's values.
struct SweepFigure {
  enum class Kind { kHeatMap, kPass, kLine };
  Kind kind = Kind::kHeatMap;
  std::string figure;  ///< a collected figure (not for kPass)
  std::string x, y, by;
};

/// A parsed sweep file.
struct Sweep {
  std::string source_path;  ///< the sweep file ("" for text)
  std::string source_text;
  std::string base_path;  ///< the base scenario file, resolved
  std::string base_text;
  std::vector<std::pair<std::string, std::string>> set;  ///< fixed key paths, YAML text values
  std::vector<SweepParameter> parameters;
  bool random = false;               ///< mode: random (else grid)
  long count = 0;                    ///< runs of a random sweep
  std::uint64_t seed = 0;            ///< seed of a random sweep
  std::vector<std::string> collect;  ///< figures of each run in results.csv
  std::vector<SweepFigure> figures;
  double timeout = 600.0;  ///< wall s a run may take before it is stopped
  /// The number of runs.
  long run_count() const;
};

/// Reads and checks a sweep file; throws ScenarioError whose message starts with the key path.
Sweep LoadSweepFile(const std::string& path);
/// Parses sweep YAML; a relative base is looked up in `dir`, then among the shipped scenarios.
Sweep ParseSweep(const std::string& yaml_text, const std::string& dir);

/// The figures a sweep may collect (summary.json's names).
const std::vector<std::string>& SweepCollectableFigures();

/// The value of every parameter for run `index`, as YAML text, in parameter order.
std::vector<std::string> SweepRunValues(const Sweep& sweep, long index);
/// Run `index`'s scenario as YAML text (the base with `set` and the run's values applied).
std::string SweepRunYaml(const Sweep& sweep, long index);
/// Run `index`'s scenario, validated by the scenario loader; throws ScenarioError naming the
/// parameter when one of its values is what the loader refuses.
Scenario SweepRunScenario(const Sweep& sweep, long index);

/// A 64-bit FNV-1a hash (hex) of the sweep file and its base scenario: the sweep's identity.
std::string SweepHash(const Sweep& sweep);
/// A 64-bit FNV-1a hash (hex) of every file under the assets folder (names and contents).
std::string AssetsHash();

}  // namespace hrisim::hri
