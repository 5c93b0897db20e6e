// Every error hrisim reports to its user is a hrisim::Error, so that one catch serves them all,
// and each keeps the message it was thrown with.
#include <gtest/gtest.h>

#include <string>
#include <type_traits>

#include "arguments.h"
#include "hrisim/control/error.h"
#include "hrisim/control/planner.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/render/video.h"

namespace {

template <typename E>
void ExpectAnHrisimError() {
  static_assert(std::is_base_of_v<hrisim::Error, E>);
  try {
    throw E("robot.initial_q[2]: 4 rad is outside joint_3's limits");
  } catch (const hrisim::Error& e) {
    EXPECT_EQ(std::string(e.what()), "robot.initial_q[2]: 4 rad is outside joint_3's limits");
  }
}

TEST(ErrorTypes, EveryUserFacingErrorIsAnHrisimError) {
  ExpectAnHrisimError<hrisim::control::ModelError>();
  ExpectAnHrisimError<hrisim::control::PlannerError>();
  ExpectAnHrisimError<hrisim::hri::ScenarioError>();
  ExpectAnHrisimError<hrisim::hri::OutputError>();
  ExpectAnHrisimError<hrisim::hri::BagError>();
  ExpectAnHrisimError<hrisim::net::DdsError>();
  ExpectAnHrisimError<hrisim::render::VideoError>();
  ExpectAnHrisimError<hrisim::app::ArgumentError>();
}

TEST(ErrorTypes, AScenarioFileErrorIsCaughtAsAnHrisimError) {
  try {
    hrisim::hri::ParseScenario("name: a\nduration: -1\n");
    FAIL() << "a negative duration was accepted";
  } catch (const hrisim::Error& e) {
    EXPECT_NE(std::string(e.what()).find("duration"), std::string::npos) << e.what();
  }
}

}  // namespace
