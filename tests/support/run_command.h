// Runs a shell command for end-to-end tests and captures its exit code and combined output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace hrisim::testing {

/// Exit code (-1 when killed by a signal) and stdout plus stderr of one command.
struct CommandResult {
  int exit_code = -1;
  std::string output;
};

/// Runs `command` through /bin/sh, waiting for it to finish.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) result.output += buffer;
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Runs the built `hrisim` binary with `arguments`.
inline CommandResult RunHrisim(const std::string& arguments) {
  return RunCommand(std::string(HRISIM_BINARY) + " " + arguments);
}

}  // namespace hrisim::testing
