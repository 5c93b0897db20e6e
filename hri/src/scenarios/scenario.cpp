// The scenario loader: YAML (yaml-cpp) to hrisim::hri::Scenario, validated against the scenario
// file's keys and ranges (README, "Scenario files"): the document, its top-level keys and the
// file; the sections are read in scenario_sections.cpp and scenario_inputs.cpp. Every error is a
// ScenarioError whose message starts with the key path.
#include "hrisim/hri/scenarios/scenario.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hrisim/control/robot_model.h"
#include "scenario_sections.h"
#include "yaml_fields.h"

namespace hrisim::hri {
namespace scenario_yaml {
namespace {

using control::RobotModel;

bool ValidName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// Sees only where each document starts.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { last = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  YAML::Mark last = YAML::Mark::null_mark();
};

// The number of YAML documents in the text (throws YAML::Exception on a syntax error). Not
// YAML::LoadAll: yaml-cpp 0.7 and 0.8 loop there for ever, allocating a null document per turn,
// when the parser stops on a token no rule takes (a stray ',' or '!' where a node should begin;
// tests/fuzz/corpus/scenario/regression_loadall_hang.yaml is such a text).
std::size_t CountDocuments(const std::string& yaml_text) {
  std::istringstream in(yaml_text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  std::size_t count = 0;
  int previous = -1;
  while (parser.HandleNextDocument(starts)) {
    if (starts.last.pos == previous) {  // no progress: the parser is stuck on this token
      throw YAML::ParserException(starts.last, "unexpected text where a value should start");
    }
    previous = starts.last.pos;
    ++count;
  }
  return count;
}

Scenario ParseDocument(const YAML::Node& root) {
  if (!root.IsDefined() || root.IsNull()) Fail(kTopLevel, "the scenario is empty");
  const Fields f(root, "",
                 {"name", "description", "duration", "run_until", "control_period",
                  "physics_substeps", "plant", "robot", "task", "controller", "trajectory",
                  "teleop", "scene", "pushes", "inputs", "expect", "regression"});
  Scenario s;
  s.name = String(f.Require("name"), "name");
  if (!ValidName(s.name)) {
    Fail("name", Quote(s.name) + " must match [a-z0-9_-]+ and have at most 64 characters");
  }
  if (f.Has("description")) s.description = String(f.Get("description"), "description");
  s.duration =
      InRange(Number(f.Require("duration"), "duration"), "duration", 0.0, true, 3600.0, false, "s");
  if (f.Has("run_until")) {
    s.run_until = InRange(Number(f.Get("run_until"), "run_until"), "run_until", 0.0, true,
                          s.duration + 3600.0, false, "s");
  }
  if (f.Has("control_period")) {
    s.control_period = InRange(Number(f.Get("control_period"), "control_period"), "control_period",
                               0.0005, false, 0.1, false, "s");
  }
  if (f.Has("physics_substeps")) {
    s.physics_substeps = Integer(f.Get("physics_substeps"), "physics_substeps", 1, 100);
  }
  if (f.Has("plant")) {
    s.plant = static_cast<PlantKind>(Enum(f.Get("plant"), "plant", {"ideal", "bullet"}));
  }
  const RobotModel model = ParseRobot(f.Require("robot"), s.robot);
  if (f.Has("teleop") && !f.Has("task")) {
    // Teleoperation drives the whole pose by default (r = 1: the elbow stays compliant).
    s.task.position = {true, true, true};
    s.task.orientation = true;
  }
  ParseTask(f.Get("task"), s.task);
  ParseController(f.Get("controller"), s.task, s.controller);
  ParseTrajectory(f.Get("trajectory"), s.duration, s.trajectory);
  ParseTeleop(f.Get("teleop"), s.duration, s.teleop);
  if (s.teleop && (s.trajectory.position || s.trajectory.orientation)) {
    Fail("teleop", "give either 'trajectory' or 'teleop', not both");
  }
  ParseScene(f.Get("scene"), s.scene);
  ParsePushes(f.Get("pushes"), model, s.duration, s.pushes);
  ParseInputs(f.Get("inputs"), model, s.run_time(), s.inputs);
  ParseExpect(f.Get("expect"), s.expect);
  ParseExpect(f.Get("regression"), s.regression, "regression");
  return s;
}

}  // namespace
}  // namespace scenario_yaml

namespace {

namespace fs = std::filesystem;
using scenario_yaml::CountDocuments;
using scenario_yaml::Fail;
using scenario_yaml::FailSyntax;
using scenario_yaml::kTopLevel;
using scenario_yaml::ParseDocument;

}  // namespace

Scenario ParseScenario(const std::string& yaml_text) {
  YAML::Node document;
  std::size_t documents = 0;
  try {
    documents = CountDocuments(yaml_text);
    if (documents == 1) document = YAML::Load(yaml_text);  // the first document only
  } catch (const YAML::Exception& e) {
    FailSyntax(e);
  }
  if (documents > 1) {
    Fail(kTopLevel, "expected one YAML document, got " + std::to_string(documents));
  }
  try {
    Scenario scenario = ParseDocument(document);
    scenario.source_text = yaml_text;
    return scenario;
  } catch (const YAML::Exception& e) {  // should not happen: every access is checked first
    Fail(kTopLevel, std::string("YAML error: ") + e.what());
  }
}

Scenario LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw ScenarioError("cannot open scenario file (it is a directory)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(std::string("cannot open scenario file (") + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError("cannot read scenario file");
  Scenario scenario = ParseScenario(text.str());
  scenario.source_path = path;
  return scenario;
}

std::string AssetsDir() {
  const char* env = std::getenv("HRISIM_ASSETS_DIR");
  if (env != nullptr && *env != '\0') return env;
  return HRISIM_ASSETS_DIR;
}

std::string ResolveAssetPath(const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(AssetsDir()) / p).lexically_normal().string();
}

}  // namespace hrisim::hri
