// A tiny DDS push client for the tests: sends one push with the deadman QoS (again under the same
// seq until a status acknowledges it), prints "applied at sim time T" once the simulator reports
// it, then asserts its liveliness every 20 ms until killed.
// Usage: dds_push_client DOMAIN LINK FX FY FZ DURATION
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "hrisim/net/dds_client.h"

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: dds_push_client DOMAIN LINK FX FY FZ DURATION\n");
    return 2;
  }
  hrisim::net::PushClient client(std::atoi(argv[1]), "helper-" + std::to_string(getpid()));
  if (!client.WaitForSimulator(10.0)) return 1;
  hrisim::net::PushRequest request;
  request.link = argv[2];
  request.force = {std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5])};
  request.duration = std::atof(argv[6]);
  const std::uint32_t seq = client.Send(request);
  auto sent = std::chrono::steady_clock::now();
  bool applied = false;
  for (;;) {
    client.AssertLiveliness();
    // As `hrisim push` does: the simulator's best-effort reader may not know this new writer yet
    // when the first sample goes out, so a push that no status acknowledges within 0.6 s is sent
    // again under the same seq (the bridge applies a resent sample once).
    if (!applied && std::chrono::steady_clock::now() - sent > std::chrono::milliseconds(600)) {
      client.Send(request, seq);
      sent = std::chrono::steady_clock::now();
    }
    if (auto status = client.TakeStatus(); status && !applied) {
      double applied_at = 0.0;
      for (const auto& ack : status->acks) {
        if (ack.client_id == client.client_id() && ack.seq == seq && ack.applied) {
          applied = true;
          applied_at = ack.applied_sim_time;
        }
      }
      if (applied) {
        std::printf("applied at sim time %.6f\n", applied_at);
        std::fflush(stdout);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
