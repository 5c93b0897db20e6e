// A DDS teleoperation client for the tests: streams a twist on rt/hrisim/target_twist at 50 Hz
// (automatic liveliness, 0.5 s lease) until killed, and prints "owner" once the simulator's
// status names it the owner of the target.
// Usage: dds_teleop_client DOMAIN VX VY VZ
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "hrisim/net/dds_client.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: dds_teleop_client DOMAIN VX VY VZ\n");
    return 2;
  }
  hrisim::net::TeleopClient client(std::atoi(argv[1]));
  if (!client.WaitForSimulator(10.0)) return 1;
  std::printf("client %s\n", client.client_id().c_str());
  std::fflush(stdout);
  const std::array<double, 3> linear{std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
  bool owner = false;
  auto next = std::chrono::steady_clock::now();
  for (;;) {
    client.SendTwist(linear, {0.0, 0.0, 0.0});
    if (auto status = client.TakeStatus(); status && !owner) {
      if (status->teleop_owner == client.client_id()) {
        owner = true;
        std::printf("owner\n");
        std::fflush(stdout);
      }
    }
    next += std::chrono::milliseconds(20);
    std::this_thread::sleep_until(next);
  }
}
