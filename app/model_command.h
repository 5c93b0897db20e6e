// `hrisim model`: the robot model at one configuration, as a table or as JSON.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace hrisim::app {

/// Options of `hrisim model` as typed on the command line (validated when run).
struct ModelOptions {
  std::string q = "0,-0.9,0,1.3,0,-0.95,0";  ///< rad
  std::string dq = "0,0,0,0,0,0,0";          ///< rad/s
  std::string urdf = "lwr4/lwr4.urdf";       ///< relative to the assets folder, or absolute
  bool json = false;
  std::string drive_model = "geared";  ///< geared or folded
  std::string plant = "model";         ///< model, or bullet: B measured from the Bullet plant
};

/// Adds the `model` subcommand to `app`, filling `options`.
CLI::App* AddModelCommand(CLI::App& app, ModelOptions& options);

/// Runs `hrisim model`; returns the exit code (0, or 2 for bad input, with the reason on stderr).
int RunModelCommand(const ModelOptions& options);

}  // namespace hrisim::app
