// hrisim: the command that wires the simulator's modules together.
#include <CLI/CLI.hpp>
#include <iostream>

#include "demo_command.h"
#include "model_command.h"
#include "push_command.h"
#include "run_command.h"

int main(int argc, char** argv) {
  CLI::App app{"hrisim: an interactive human-robot-interaction simulator of a KUKA LWR4 arm"};
  app.require_subcommand(1);
  hrisim::app::ModelOptions model_options;
  CLI::App* model = hrisim::app::AddModelCommand(app, model_options);
  hrisim::app::RunOptions run_options;
  CLI::App* run = hrisim::app::AddRunCommand(app, run_options);
  hrisim::app::DemoOptions demo_options;
  CLI::App* demo = hrisim::app::AddDemoCommand(app, demo_options);
  hrisim::app::PushOptions push_options;
  CLI::App* push = hrisim::app::AddPushCommand(app, push_options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  if (model->parsed()) return hrisim::app::RunModelCommand(model_options);
  if (run->parsed()) return hrisim::app::RunRunCommand(run_options);
  if (demo->parsed()) return hrisim::app::RunDemoCommand(demo_options);
  if (push->parsed()) return hrisim::app::RunPushCommand(push_options);
  return 2;
}
