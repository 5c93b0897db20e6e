#include "hrisim/hri/reports/replay.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <thread>

#include "hrisim/hri/simulation/topics.h"

namespace hrisim::hri {
namespace {

std::shared_ptr<const Scenario> ParseRecorded(const std::string& text, const std::string& what) {
  try {
    return std::make_shared<const Scenario>(ParseScenario(text));
  } catch (const ScenarioError& e) {
    throw BagError(what + ": " + e.what());
  }
}

}  // namespace

Recording LoadRecording(const std::string& dir) {
  const BagReader bag(dir);
  Recording rec;
  rec.dir = dir;
  rec.custom = bag.custom();
  const auto custom = [&rec](const std::string& key) {
    const auto found = rec.custom.find(key);
    return found == rec.custom.end() ? std::string() : found->second;
  };
  const std::string format_text = custom("hrisim_recording");
  if (format_text.empty()) {
    throw BagError(dir +
                   ": not an hrisim recording (metadata.yaml has no "
                   "custom_data.hrisim_recording)");
  }
  int format = 0;
  try {
    std::size_t used = 0;
    format = std::stoi(format_text, &used);
    if (used != format_text.size()) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw BagError(dir + ": custom_data.hrisim_recording '" + format_text +
                   "' is not a whole number");
  }
  if (format > kRecordingFormat) {
    throw BagError(dir + ": recorded in format " + std::to_string(format) + " by hrisim " +
                   custom("hrisim_version") + ", newer than the formats this hrisim reads (1.." +
                   std::to_string(kRecordingFormat) + ")");
  }
  if (format < 1) throw BagError(dir + ": custom_data.hrisim_recording must be 1 or more");
  rec.format = format;
  for (const auto& [topic, type] :
       {std::pair<std::string, std::string>{topics::kSession.ros, topics::kSession.type},
        {topics::kInputs.ros, topics::kInputs.type}}) {
    const auto found = bag.topics().find(topic);
    if (found == bag.topics().end()) throw BagError(dir + ": no topic " + topic);
    if (found->second != type) {
      throw BagError(dir + ": topic " + topic + " has type " + found->second + ", not " + type);
    }
  }
  const std::string session_topic = topics::kSession.ros;
  const std::vector<std::vector<std::uint8_t>> sessions = bag.Read(session_topic);
  if (sessions.empty()) throw BagError(dir + ": " + session_topic + " holds no message");
  const std::string session_text = cdr::DecodeString(sessions[0], dir + ": " + session_topic);
  const std::size_t line = session_text.find('\n');
  if (session_text.rfind("hrisim ", 0) != 0 || line == std::string::npos) {
    throw BagError(dir + ": " + session_topic + " does not start with 'hrisim VERSION'");
  }
  rec.version = session_text.substr(7, line - 7);
  RecordedSegment first;
  first.scenario = ParseRecorded(session_text.substr(line + 1), dir + ": the recorded scenario");
  const std::string recorded_robot = custom("robot_urdf_hash");
  const std::string robot_here = FileHash(first.scenario->robot.urdf, rec.hash_basis());
  if (!recorded_robot.empty() && recorded_robot != robot_here) {
    throw BagError(dir + ": recorded with another robot: " + custom("robot") + " with URDF hash " +
                   recorded_robot + "; here " + first.scenario->robot.urdf +
                   (robot_here.empty() ? " cannot be read" : " has hash " + robot_here));
  }
  rec.segments.push_back(std::move(first));
  const std::string inputs_topic = topics::kInputs.ros;
  const std::vector<std::vector<std::uint8_t>> inputs = bag.Read(inputs_topic);
  long last_tick = 0;
  bool ended = false;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string what = dir + ": " + inputs_topic + " message " + std::to_string(i + 1);
    if (ended) throw BagError(what + ": comes after the recording's end");
    RecordedInput in = cdr::DecodeInput(inputs[i], what);
    JournalEntry& e = in.entry;
    const std::size_t segment = rec.segments.size() - 1;
    if (e.segment != segment) {
      throw BagError(what + ": segment " + std::to_string(e.segment) + ", expected " +
                     std::to_string(segment));
    }
    if (e.tick < last_tick) {
      throw BagError(what + ": tick " + std::to_string(e.tick) + " comes before tick " +
                     std::to_string(last_tick));
    }
    last_tick = e.tick;
    RecordedSegment& current = rec.segments.back();
    current.ticks = e.tick;
    switch (e.input.kind) {
      case SessionInput::Kind::kSwap: {
        RecordedSegment next;
        next.scenario = ParseRecorded(in.scenario_text, what + ": its scenario");
        rec.segments.push_back(std::move(next));
        last_tick = 0;
        break;
      }
      case SessionInput::Kind::kEnd:
        ended = true;
        rec.trajectory_hash = e.hash;
        break;
      default:
        current.inputs.push_back(e);
        break;
    }
  }
  rec.exact = ended && custom("exact") != "false";
  return rec;
}

void Replayer::Run(const Callback& on_start, const Callback& on_tick, const Callback& on_end,
                   bool realtime) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  double sim_elapsed = 0.0;
  std::unique_ptr<Session> previous;
  for (std::size_t k = 0; k < recording_.segments.size(); ++k) {
    const RecordedSegment& segment = recording_.segments[k];
    auto session = std::make_unique<Session>(*segment.scenario, laws_);
    if (previous) session->arbiter().ContinueIds(previous->arbiter());
    if (on_start) on_start(*session, k);
    std::size_t next = 0;
    const double dt = segment.scenario->control_period;
    while (true) {
      for (; next < segment.inputs.size() && segment.inputs[next].tick == session->ticks();
           ++next) {
        ApplySessionInput(*session, segment.inputs[next].input);
      }
      if (session->ticks() >= segment.ticks) break;
      if (realtime) {
        std::this_thread::sleep_until(wall_start + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(sim_elapsed)));
      }
      session->Tick();
      sim_elapsed += dt;
      ++ticks_;
      hash_.Add(session->last().q, session->last().dq);
      if (on_tick) on_tick(*session, k);
    }
    if (on_end) on_end(*session, k);
    previous = std::move(session);
  }
}

namespace {

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// A finite list of numbers in flow style, each written so that it reads back exactly.
YAML::Node List(const double* v, int n) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (int i = 0; i < n; ++i) list.push_back(Number(v[i]));
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

// The node as plain scalars become numbers again when the emitter writes them unquoted.
YAML::Node Scalar(const std::string& text) { return YAML::Node(text); }

}  // namespace

std::string ScenarioFromSegment(const RecordedSegment& segment, const RunMetrics& metrics,
                                double margin, const std::string& source) {
  const Scenario& scenario = *segment.scenario;
  YAML::Node root = YAML::Load(scenario.source_text);
  const double dt = scenario.control_period;
  // `hrisim run` ticks run_time / control_period + 1 times. The duration stays: the plan (q_d up to
  // the end, the free joints chosen along it) is the live session's, and past the end the arm
  // holds as the live session held it.
  const double run_time = std::max(1, static_cast<int>(segment.ticks) - 1) * dt;
  if (std::lround(run_time / dt) == std::lround(scenario.duration / dt)) {
    root.remove("run_until");
  } else {
    root["run_until"] = Scalar(Number(run_time));
  }
  // The recorded inputs, at their ticks' times.
  std::vector<std::pair<long, YAML::Node>> recorded;  // the journal's inputs, with their ticks
  const control::RobotModel model = control::RobotModel::FromUrdfFile(scenario.robot.urdf);
  for (const JournalEntry& e : segment.inputs) {
    if (e.tick >= segment.ticks) continue;  // after the last tick: it acted on none
    const SessionInput& in = e.input;
    YAML::Node item;
    item["t"] = Scalar(Number(static_cast<double>(e.tick) * dt));
    const double* v = in.values.data();
    switch (in.kind) {
      case SessionInput::Kind::kPush: {
        const AdmittedPush& p = in.push;
        YAML::Node push;
        push["id"] = Scalar(std::to_string(p.id));
        push["client"] = Scalar(std::to_string(p.client));
        push["link"] = model.joints()[static_cast<std::size_t>(p.link_index)].link_name;
        push["point"] = List(p.point.data(), 3);
        push["force"] = List(p.force.data(), 3);
        push["torque"] = List(p.torque.data(), 3);
        if (p.start >= 0.0) push["start"] = Scalar(Number(p.start));
        push["duration"] = Scalar(Number(p.duration));
        push["profile"] = PushProfileName(p.profile);
        if (p.force_clamped) push["force_clamped"] = true;
        if (p.torque_clamped) push["torque_clamped"] = true;
        item["push"] = push;
        break;
      }
      case SessionInput::Kind::kEndClient:
        item["end_client"] = Scalar(std::to_string(in.client));
        break;
      case SessionInput::Kind::kTakeControl:
        item["take_control"] = true;
        break;
      case SessionInput::Kind::kTeleopStop:
        item["teleop_stop"] = true;
        break;
      case SessionInput::Kind::kTarget: {
        YAML::Node target;
        target["id"] = Scalar(std::to_string(in.teleop_id));
        target["position"] = List(v, 3);
        if (v[3] != 0.0 || v[4] != 0.0 || v[5] != 0.0 || v[6] != 0.0) {
          target["orientation"] = List(v + 3, 4);
        }
        item["target"] = target;
        break;
      }
      case SessionInput::Kind::kTwist: {
        YAML::Node twist;
        twist["id"] = Scalar(std::to_string(in.teleop_id));
        twist["linear"] = List(v, 3);
        twist["angular"] = List(v + 3, 3);
        twist["frame"] = in.tool_frame ? "tool" : "world";
        twist["hold"] = Scalar(Number(in.hold));
        item["twist"] = twist;
        break;
      }
      default:
        continue;  // pause and resume change no tick
    }
    recorded.emplace_back(e.tick, item);
  }
  // The scenario's own `inputs` (a session of a scenario written this way) acted too: they stay,
  // each at its tick's time and after the recorded inputs of that tick (the live session applied
  // those before the tick, the scenario's own within it); those past the last tick acted on none.
  std::vector<std::pair<long, YAML::Node>> own;
  if (const YAML::Node list = root["inputs"]; list && list.IsSequence()) {
    for (std::size_t i = 0; i < list.size() && i < scenario.inputs.size(); ++i) {
      const long tick = std::lround(scenario.inputs[i].t / dt);
      if (tick >= segment.ticks) continue;
      YAML::Node item = YAML::Clone(list[i]);
      item["t"] = Scalar(Number(static_cast<double>(tick) * dt));
      own.emplace_back(tick, item);
    }
  }
  YAML::Node inputs(YAML::NodeType::Sequence);
  for (std::size_t i = 0, j = 0; i < recorded.size() || j < own.size();) {
    if (j < own.size() && (i == recorded.size() || own[j].first < recorded[i].first)) {
      inputs.push_back(own[j++].second);
    } else {
      inputs.push_back(recorded[i++].second);
    }
  }
  root.remove("inputs");
  if (inputs.size() > 0) root["inputs"] = inputs;
  // Each maximum with the margin, and a floor so that a recorded zero does not demand zero.
  const double up = 1.0 + margin;
  auto limit = [up](double value, double floor) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", std::max(value * up, floor));
    return Scalar(text);
  };
  constexpr double kDeg = 180.0 / std::numbers::pi;
  YAML::Node expect;
  expect["max_position_error"] = limit(metrics.max_position_error, 1e-6);
  expect["max_orientation_error_deg"] = limit(metrics.max_orientation_error * kDeg, 1e-4);
  expect["max_final_position_error"] = limit(metrics.final_position_error, 1e-6);
  expect["max_final_orientation_error_deg"] = limit(metrics.final_orientation_error * kDeg, 1e-4);
  expect["max_final_joint_error"] = limit(metrics.final_joint_error, 1e-6);
  expect["max_observer_error_rms"] = limit(metrics.observer_error_rms(), 1e-6);
  expect["max_contact_ticks"] =
      static_cast<int>(std::ceil(static_cast<double>(metrics.tool_contact_ticks) * up));
  if (metrics.tool_contact_ticks > 0) {
    expect["min_contact_ticks"] =
        static_cast<int>(std::floor(static_cast<double>(metrics.tool_contact_ticks) / up));
  }
  YAML::Node reflexes(YAML::NodeType::Sequence);
  std::vector<std::string> seen;
  for (const control::Reflex& r : metrics.reflexes) {
    if (std::find(seen.begin(), seen.end(), r.name) != seen.end()) continue;
    seen.push_back(r.name);
    reflexes.push_back(r.name);
  }
  if (reflexes.size() > 0) {
    reflexes.SetStyle(YAML::EmitterStyle::Flow);
    expect["allow_reflexes"] = reflexes;
  }
  root["expect"] = expect;
  root.remove("regression");  // the scenario's own bounds are for its script, not this session
  YAML::Emitter out;
  out << root;
  std::ostringstream text;
  char margin_text[32];
  std::snprintf(margin_text, sizeof margin_text, "%g", margin * 100.0);
  text << "# " << source << ": " << segment.ticks << " ticks, " << recorded.size()
       << " recorded inputs at their ticks' times";
  if (!own.empty()) text << " (and " << own.size() << " of the scenario's own)";
  text << "; expect: the replay's maxima + " << margin_text << " %\n" << out.c_str() << "\n";
  return text.str();
}

}  // namespace hrisim::hri
