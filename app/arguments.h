// Parsing and validation of command-line values shared by the hrisim subcommands.
#pragma once

#include <signal.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "hrisim/control/error.h"

namespace hrisim::app {

/// A bad command-line value; the message names the argument and the allowed range. Exit code 2.
class ArgumentError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// Parses "v1,v2,...,vN" for the argument `name`; throws ArgumentError on a wrong count or
/// non-number.
std::vector<double> ParseNumberList(const std::string& name, const std::string& text,
                                    std::size_t expected_count);

/// Parses one finite number for the argument `name`; throws ArgumentError otherwise.
double ParseNumber(const std::string& name, const std::string& text);

/// Parses `count` finite numbers given as separate words (an empty list gives zeros); throws
/// ArgumentError naming `name[i]` on a bad one or on a wrong count.
std::vector<double> ParseNumbers(const std::string& name, const std::vector<std::string>& items,
                                 std::size_t count);

/// Blocks SIGINT and SIGTERM in the calling thread (call before any thread starts: they inherit
/// the mask) and returns the set, for WaitStopSignal.
sigset_t BlockStopSignals();

/// Waits up to `seconds` for a signal of `set` (blocked); true when one came.
bool WaitStopSignal(const sigset_t& set, double seconds);

/// The control laws a command offers: the built-in ones, the paper's first, then "external" (a law
/// in another process over DDS) when `with_external`.
std::vector<std::string> ControlLawNames(bool with_external);

/// `names` joined as "a, b or c", for a help text.
std::string JoinAlternatives(const std::vector<std::string>& names);

/// runs/<name>-<local time as YYYYmmdd-HHMMSS>: the default output folder of a run.
std::string DefaultOutDir(const std::string& name);

/// A scenario path as typed: an existing file, else assets/scenarios/NAME or NAME.yaml; unchanged
/// when none exists (loading then reports it missing).
std::string FindScenarioFile(const std::string& name);

/// Why `name` names no scenario: neither a file nor a shipped scenario, with the nearest shipped
/// name and the list of them.
std::string MissingScenarioMessage(const std::string& name);

}  // namespace hrisim::app
