// hrisim: the command that wires the simulator's modules together.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "compare_command.h"
#include "demo_command.h"
#include "hrisim/hri/scenarios/spelling.h"
#include "model_command.h"
#include "push_command.h"
#include "replay_command.h"
#include "run_command.h"
#include "sweep_command.h"
#include "target_command.h"

namespace {

// Help lines that read "--force FX FY FZ (required)": the value's own name, without CLI11's
// "TEXT x 3" or validator text (the ranges are in the descriptions).
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override {
    std::string out;
    if (opt->get_type_size() != 0) {
      const std::string type = opt->get_type_name();
      const std::string name = type.substr(0, type.find(':'));
      if (!name.empty()) out += " " + name;
      if (!opt->get_default_str().empty()) out += " [" + opt->get_default_str() + "]";
    }
    if (opt->get_required()) out += " (required)";
    return out;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hrisim: an interactive human-robot-interaction simulator of a KUKA LWR4 arm",
               "hrisim"};
  app.formatter(std::make_shared<HelpFormatter>());
  app.require_subcommand(1);
  app.set_version_flag("--version", "hrisim " HRISIM_VERSION, "print the version and exit");
  hrisim::app::ModelOptions model_options;
  CLI::App* model = hrisim::app::AddModelCommand(app, model_options);
  hrisim::app::RunOptions run_options;
  CLI::App* run = hrisim::app::AddRunCommand(app, run_options);
  hrisim::app::DemoOptions demo_options;
  CLI::App* demo = hrisim::app::AddDemoCommand(app, demo_options);
  hrisim::app::ReplayOptions replay_options;
  CLI::App* replay = hrisim::app::AddReplayCommand(app, replay_options);
  hrisim::app::PushOptions push_options;
  CLI::App* push = hrisim::app::AddPushCommand(app, push_options);
  hrisim::app::TargetOptions target_options;
  CLI::App* target = hrisim::app::AddTargetCommand(app, target_options);
  hrisim::app::CompareOptions compare_options;
  CLI::App* compare = hrisim::app::AddCompareCommand(app, compare_options);
  hrisim::app::SweepOptions sweep_options;
  CLI::App* sweep = hrisim::app::AddSweepCommand(app, sweep_options);
  // A bare `hrisim` prints the usage; an unknown command is named, with the nearest one.
  if (argc < 2) {
    std::cout << app.help();
    return 2;
  }
  const std::string first = argv[1];
  if (!first.empty() && first[0] != '-') {
    std::vector<std::string> commands;
    for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
    if (std::find(commands.begin(), commands.end(), first) == commands.end()) {
      std::string list;
      for (const std::string& c : commands) list += (list.empty() ? "" : ", ") + c;
      std::cerr << "hrisim: unknown command '" << first << "'"
                << hrisim::hri::DidYouMean(first, commands) << "; the commands are " << list
                << " (hrisim --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ArgumentMismatch& e) {
    // CLI11 says "--force: At least 3 required but received 2": say what the option is, too.
    const std::string what = e.what();
    const std::string name = what.substr(0, what.find(':'));
    for (const CLI::App* sub : app.get_subcommands({})) {
      if (!sub->parsed()) continue;
      if (const CLI::Option* option = sub->get_option_no_throw(name)) {
        std::cerr << "hrisim " << sub->get_name() << ": " << name << " " << option->get_type_name()
                  << " (" << option->get_description() << ")" << what.substr(name.size())
                  << "\nRun with --help for more information.\n";
        return 2;
      }
    }
    app.exit(e);
    return 2;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  if (model->parsed()) return hrisim::app::RunModelCommand(model_options);
  if (run->parsed()) return hrisim::app::RunRunCommand(run_options);
  if (demo->parsed()) return hrisim::app::RunDemoCommand(demo_options);
  if (replay->parsed()) return hrisim::app::RunReplayCommand(replay_options);
  if (push->parsed()) return hrisim::app::RunPushCommand(push_options);
  if (target->parsed()) return hrisim::app::RunTargetCommand(target_options);
  if (compare->parsed()) return hrisim::app::RunCompareCommand(compare_options);
  if (sweep->parsed()) return hrisim::app::RunSweepCommand(sweep_options);
  return 2;
}
