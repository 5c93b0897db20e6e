// The DDS side of an external controller for hrisim (docs/EXTERNAL_CONTROLLER.md), on Cyclone
// DDS's C API: it reads the URDF from rt/robot_description, each control tick's state and
// reference, and answers with joint torques stamped like the state. Copy it to start your own.
#pragma once

#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrisim::examples {

/// One control tick as hrisim sends it (world frame, SI units).
struct Tick {
  std::int64_t stamp_ns = 0;       ///< the tick's sim time: the stamp the answer must carry
  std::vector<std::string> names;  ///< the URDF's joints, base to tip
  std::array<double, 7> q{}, dq{}, effort{};             ///< rad, rad/s, N m (last applied torque)
  std::array<double, 3> position{};                      ///< desired tool tip position, m
  std::array<double, 4> orientation{0, 0, 0, 1};         ///< desired tool orientation, x y z w
  std::array<double, 3> velocity{}, angular_velocity{};  ///< m/s, rad/s
  std::array<double, 3> acceleration{}, angular_acceleration{};  ///< m/s^2, rad/s^2
  std::array<double, 7> q_d{}, dq_d{}, ddq_d{};                  ///< rad, rad/s, rad/s^2
};

/// A DDS call failed; the message names it.
class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A participant on `domain` with the readers and the command writer. Throws ClientError.
class ControllerClient {
 public:
  explicit ControllerClient(int domain);
  ~ControllerClient();
  ControllerClient(const ControllerClient&) = delete;
  ControllerClient& operator=(const ControllerClient&) = delete;

  /// The newest URDF on rt/robot_description, waiting up to `timeout` s; none on timeout.
  std::optional<std::string> WaitForDescription(double timeout);
  /// A URDF that arrived since the last call (a scenario with another robot), if any.
  std::optional<std::string> NewDescription();
  /// The next state with its reference, waiting up to `timeout` s; none on timeout. Older
  /// states not yet answered are skipped (only the newest matters).
  std::optional<Tick> WaitForTick(double timeout);
  /// Answers the state stamped `stamp_ns` with `effort` (N m, URDF joint order); `names` may be
  /// empty or the 7 joint names in the order of `effort`.
  void Answer(std::int64_t stamp_ns, const std::vector<double>& effort,
              const std::vector<std::string>& names = {});
  /// True once hrisim's state writer is no longer there (after it was).
  bool SimulatorGone() const;

 private:
  void Create();  // the readers, the writer and the waitsets
  void TakeReferences();
  dds_entity_t participant_ = 0;
  dds_entity_t description_reader_ = 0, state_reader_ = 0, reference_reader_ = 0;
  dds_entity_t command_writer_ = 0;
  dds_entity_t description_waitset_ = 0, waitset_ = 0;
  // The last references in arrival order (a new session's stamps start again from 0).
  std::deque<std::pair<std::int64_t, Tick>> references_;
  mutable bool seen_simulator_ = false;
};

}  // namespace hrisim::examples
