// docs/REFERENCE.md's table of limits against the values the code uses: every row's numbers, in the
// order the row gives them, must be the defaults of the limits headers (control/limits.h,
// hri/limits.h, net::ViewerOptions, view/camera.h, render/video.h, the DDS bridge's sample hold);
// a row the test does not know fails, so a new limit gets a check.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "dds_samples.h"
#include "hrisim/control/limits.h"
#include "hrisim/hri/limits.h"
#include "hrisim/net/viewer_server.h"
#include "hrisim/render/video.h"
#include "hrisim/view/camera.h"

namespace {

const std::string kReference = std::string(HRISIM_SOURCE_DIR) + "/docs/REFERENCE.md";

// The rows of the "## Limits" table: name -> default cell.
std::vector<std::pair<std::string, std::string>> LimitRows() {
  std::ifstream in(kReference);
  std::string line;
  bool in_section = false;
  std::vector<std::pair<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Limits";
    if (!in_section || line.rfind("| ", 0) != 0 || line.rfind("| limit |", 0) == 0) continue;
    // Cells split at the pipes that Markdown does not escape (\| is a pipe inside a cell).
    std::vector<std::string> cells;
    std::string cell;
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '|' && line[i - 1] != '\\') {
        const auto first = cell.find_first_not_of(' ');
        const auto last = cell.find_last_not_of(' ');
        cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    if (cells.size() >= 2) rows.emplace_back(cells[0], cells[1]);
  }
  return rows;
}

// The numbers of a cell in order; "2 pi" reads as 2 pi; the exponents of units (m/s^2) are not
// numbers of the row.
std::vector<double> NumbersOf(const std::string& text) {
  std::vector<double> out;
  const std::regex number(R"((-?\d+(\.\d+)?)( pi\b)?)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
       it != std::sregex_iterator(); ++it) {
    if (it->position() > 0 && text[it->position() - 1] == '^') continue;
    double v = std::stod((*it)[1].str());
    if ((*it)[3].matched) v *= std::numbers::pi;
    out.push_back(v);
  }
  return out;
}

TEST(LimitsTable, EveryRowIsTheCodesDefault) {
  const hrisim::hri::PushLimits push;
  const hrisim::hri::TeleopLimits teleop;
  const hrisim::control::MotionLimits motion;
  const hrisim::control::ReflexLimits reflex;
  const hrisim::net::ViewerOptions viewer;
  namespace view = hrisim::view;
  constexpr double kPi = std::numbers::pi;
  // HTTP status and WebSocket close codes the rows quote are listed as they are.
  const std::map<std::string, std::vector<double>> expected = {
      {"push force", {push.max_force}},
      {"push torque", {push.max_torque}},
      {"push point distance from the link origin", {push.max_point_distance}},
      {"push duration", {0.0, push.max_duration}},
      {"strings (link, client id)", {double(push.max_string_length)}},
      {"clients pushing at once", {double(push.max_clients)}},
      {"pushes per client", {push.max_rate_per_client, push.rate_burst}},
      {"DDS wrench sample hold", {hrisim::net::detail::kWrenchHold * 1e3}},
      {"teleoperation target distance from the origin", {teleop.max_target_distance}},
      {"teleoperation twist", {teleop.max_linear_speed, teleop.max_angular_speed}},
      {"teleoperation twist hold, ownership", {teleop.twist_hold * 1e3, teleop.ownership_timeout}},
      {"teleoperation motion",
       {motion.linear_velocity, motion.linear_acceleration, motion.linear_jerk,
        motion.angular_velocity, motion.angular_acceleration, motion.angular_jerk}},
      {"viewer streams (WebSocket, `/stream.mjpg`)",
       {double(viewer.max_streams), 503, double(viewer.max_streams_per_peer), 429,
        hrisim::net::kStreamWriteTimeout}},
      {"viewer request connections (a request being read or answered, a keep-alive wait)",
       {double(viewer.max_requests), 503, double(viewer.max_requests_per_peer),
        double(viewer.max_requests_per_peer), 429}},
      {"viewer requests per address", {viewer.requests_per_second, viewer.request_burst, 429}},
      {"wrong viewer tokens",
       {double(viewer.auth_failures), viewer.auth_window, 429, viewer.auth_block}},
      {"viewer request deadlines",
       {viewer.header_timeout, viewer.body_timeout, viewer.idle_timeout}},
      {"HTTP request size", {viewer.max_request_bytes / 1024.0, 413}},
      {"WebSocket message size", {viewer.max_ws_message_bytes / 1024.0, 1009}},
      {"frames, state per client", {viewer.frame_rate, viewer.state_rate}},
      {"drag spring, drag push, release fade",
       {viewer.drag_stiffness, viewer.drag_push_duration, viewer.drag_release,
        viewer.drag_release_max, viewer.drag_release_rate}},
      {"picture size a page may ask",
       {double(view::kMinPictureWidth), double(view::kMinPictureHeight),
        double(view::kMaxPictureWidth), double(view::kMaxPictureHeight)}},
      {"camera target",
       {view::kCameraTargetReach, view::kCameraTargetMinZ, view::kCameraTargetMaxZ}},
      {"plot history", {viewer.history_seconds}},
      {"reflexes: task error",
       {reflex.task_position_error, reflex.task_orientation_error * 180.0 / kPi}},
      {"reflexes: joint position, speed", {}},
      {"reflexes: torque saturation", {reflex.saturation_time * 1e3}},
      {"recording journal", {double(hrisim::hri::kJournalCapacity)}},
      {"video",
       {double(hrisim::render::kMinVideoFps), double(hrisim::render::kMaxVideoFps),
        double(view::kMinPictureWidth), double(view::kMinPictureHeight),
        double(view::kMaxPictureWidth), double(view::kMaxPictureHeight)}},
  };
  const auto rows = LimitRows();
  ASSERT_GE(rows.size(), expected.size()) << "the table in " << kReference;
  std::map<std::string, int> seen;
  for (const auto& [name, cell] : rows) {
    ++seen[name];
    const auto it = expected.find(name);
    if (it == expected.end()) {
      ADD_FAILURE() << "a limit the test does not check: '" << name << "' (" << cell << ")";
      continue;
    }
    const std::vector<double> numbers = NumbersOf(cell);
    ASSERT_EQ(numbers.size(), it->second.size()) << name << ": " << cell;
    for (std::size_t i = 0; i < numbers.size(); ++i) {
      // The table prints 3 significant digits at least (2 pi as "2 pi").
      EXPECT_NEAR(numbers[i], it->second[i], 1e-9 * std::max(1.0, std::abs(it->second[i])))
          << name << ": number " << i + 1 << " of '" << cell << "'";
    }
  }
  for (const auto& entry : expected) EXPECT_EQ(seen[entry.first], 1) << entry.first;
}

// The input queue's size, said in the paragraph under the table.
TEST(LimitsTable, TheInputQueueIsAsDocumented) {
  std::ifstream in(kReference);
  std::stringstream text;
  text << in.rdbuf();
  const std::string needle =
      "of " + std::to_string(hrisim::hri::kInputQueueCapacity) + " commands is full";
  EXPECT_NE(text.str().find(needle), std::string::npos) << needle;
}

}  // namespace
