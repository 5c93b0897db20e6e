// `hrisim demo` reports a reflex on its terminal, one line an event: the scenario asks joint 1 for
// more than its speed limit 0.26 s after the start, the joint_velocity reflex stops the arm, and
// the status says so until a reset.
#include "demo_util.h"

namespace hrisim::fault {
namespace {

constexpr int kDomain = 74;

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(DemoReflex, OneTerminalLinePerReflex) {
  Demo demo(kDomain, {HRISIM_REFLEX_SCENARIO, "--no-render"});
  ASSERT_TRUE(demo.started()) << demo.Output();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::string output;
  while (std::chrono::steady_clock::now() < end &&
         (output = demo.Output()).find("reflex joint_velocity") == std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_NE(output.find("hrisim demo: reflex joint_velocity at sim time 0.2"), std::string::npos)
      << output;
  EXPECT_NE(output.find(", joint 1: value 1.9"), std::string::npos) << output;
  EXPECT_NE(output.find("the arm is stopped until a reset"), std::string::npos) << output;
  const std::optional<json> status = demo.Status();
  ASSERT_TRUE(status);
  EXPECT_EQ((*status)["mode"], "reflex");
  EXPECT_EQ((*status)["reflex"]["name"], "joint_velocity");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  output = demo.Output();
  EXPECT_EQ(Count(output, "hrisim demo: reflex "), 1u) << output;  // latched: reported once
  EXPECT_EQ(demo.Stop(), 0);
  // The stop line counts the whole run's pushes, every session summed (here one, without pushes).
  output = demo.Output();
  EXPECT_NE(output.find("; pushes accepted 0, applied 0, rejected 0 (in 1 session); DDS samples 0"),
            std::string::npos)
      << output;
}

}  // namespace
}  // namespace hrisim::fault
