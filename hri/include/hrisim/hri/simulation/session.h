// A session: the tick loop that wires the planner, the controller, the push arbiter and the plant
// (docs/DESIGN.md, "One control tick"). One thread calls Tick(); others may submit pushes.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/joint_trajectory.h"
#include "hrisim/control/online_reference.h"
#include "hrisim/control/planner.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/plant.h"
#include "hrisim/hri/simulation/push.h"

namespace hrisim::hri {

/// Everything one control tick measured and commanded (world frame, SI units).
struct TickRecord {
  double t = 0.0;  ///< s
  control::Vector7 q = control::Vector7::Zero(), dq = control::Vector7::Zero(),
                   q_d = control::Vector7::Zero(), tau = control::Vector7::Zero(),
                   gamma = control::Vector7::Zero(), tau_ext = control::Vector7::Zero(),
                   joint_error = control::Vector7::Zero();           ///< rad, rad/s, N m
  Eigen::Vector3d position = Eigen::Vector3d::Zero();                ///< tool tip, m
  Eigen::Vector3d desired_position = Eigen::Vector3d::Zero();        ///< m
  Eigen::Vector4d desired_quaternion = Eigen::Vector4d(1, 0, 0, 0);  ///< tool reference, w x y z
  Eigen::Vector4d quaternion = Eigen::Vector4d(1, 0, 0, 0);          ///< tool, w x y z
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();          ///< p_d - p, m
  double orientation_error = 0.0;                                    ///< geodesic, rad
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();  ///< sum of active push forces, N
  std::size_t active_pushes = 0;
  bool contact = false;                    ///< the robot touched something during the tick
  bool tool_contact = false;               ///< the tool touched an obstacle or the table
  std::vector<std::string> contact_pairs;  ///< what touched what during the tick ("tool/middle")
  bool saturated = false;
  bool dls_active = false;
  bool safe_mode = false;  ///< a reflex has stopped the arm
  /// The reflex that tripped during this tick (set on that tick only), stamped with its time.
  std::optional<control::Reflex> new_reflex;
};

/// Teleoperation state of a session (world frame, SI units).
struct TeleopStatus {
  bool live = false;          ///< an operator took control: the script's motion has ended
  std::uint64_t last_id = 0;  ///< id of the newest live sample applied (0 before the first)
  std::uint64_t applied = 0;  ///< live samples applied
  std::uint64_t clipped = 0;  ///< targets moved into the workspace
  std::string message;        ///< why the newest clipped target was moved ("" when none was)
  std::optional<Eigen::Vector3d> target;  ///< the target used, m (none while twisting or at rest)
  std::optional<Eigen::Quaterniond> target_orientation;
};

/// One run of a scenario.
class Session {
 public:
  /// Builds model, plant, planner, IK table and controller; throws ScenarioError naming the key
  /// (an infeasible or unreachable trajectory is refused here, before the run starts).
  /// `laws` adds to the built-in laws (the DDS layer's "external"); null: the built-in ones.
  explicit Session(const Scenario& scenario,
                   std::shared_ptr<const control::ControlLawRegistry> laws = nullptr);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Advances one control period.
  void Tick();
  /// True once the scenario's duration has been simulated.
  bool done() const;
  /// Simulated time of the next tick, s.
  double time() const;
  /// The record of the last tick.
  const TickRecord& last() const { return last_; }
  /// Validates, clamps and expires pushes from every source.
  PushArbiter& arbiter() { return *arbiter_; }
  const PushArbiter& arbiter() const { return *arbiter_; }
  const Scenario& scenario() const { return scenario_; }
  const control::Controller& controller() const { return *controller_; }
  /// The plant-side model (the controller's may carry a mass error).
  const control::RobotModel& model() const { return *plant_model_; }
  /// The same model, shared: it outlives this session for whoever holds it.
  std::shared_ptr<const control::RobotModel> shared_model() const { return plant_model_; }
  /// The online reference generator of a teleoperation scenario or of a session an operator took
  /// control of (nullptr otherwise).
  control::OnlineReference* online_reference() { return online_.get(); }
  const control::OnlineReference* online_reference() const { return online_.get(); }
  /// Hands the tool to an operator: from the current reference (pose, velocity, acceleration and
  /// q_d), the online reference and CLIK take over and the script's motion, commands and pushes
  /// end (scripted pushes in force fade out over 0.5 s; other sources' pushes stay). Idempotent.
  void TakeControl();
  /// A live pose target (world frame, m; no orientation keeps the last target's or the current
  /// one), applied from the next tick; takes control first. `id` numbers it (0: a scripted one).
  void ApplyTarget(const Eigen::Vector3d& position,
                   const std::optional<Eigen::Quaterniond>& orientation, std::uint64_t id);
  /// A live twist (m/s, rad/s; in the tool frame or the world's) holding for `hold` s of sim
  /// time; takes control first.
  void ApplyTwist(const Eigen::Vector3d& linear, const Eigen::Vector3d& angular, bool tool_frame,
                  double hold, std::uint64_t id);
  /// The operator is gone: the reference comes to rest within the limits where it is.
  void StopTeleop();
  const TeleopStatus& teleop() const { return teleop_; }
  /// The push wrenches of the last tick's first substep.
  const std::vector<ActiveWrench>& active_wrenches() const { return tick_wrenches_; }
  /// The reflex that stopped the arm, if any (latched until the session is rebuilt).
  const std::optional<control::Reflex>& reflex() const { return reflex_; }
  /// Number of ticks done.
  long ticks() const { return tick_; }
  /// Total control ticks of the scenario.
  long total_ticks() const { return total_ticks_; }

 private:
  // The controller of `options` with the law from laws_.
  std::unique_ptr<control::Controller> MakeController(
      const control::ControllerOptions& options) const;
  Scenario scenario_;
  std::shared_ptr<const control::RobotModel> plant_model_;
  std::unique_ptr<control::RobotModel> controller_model_;
  std::unique_ptr<control::PoseTrajectory> trajectory_;
  std::unique_ptr<control::JointTrajectory> joints_;
  // Teleoperation (scenario.teleop): the online reference and q_d, and the next scripted command.
  std::unique_ptr<control::OnlineReference> online_;
  std::unique_ptr<control::OnlineClik> clik_;
  // Built with a scripted session for TakeControl (nullptr once taken, or with a teleop block).
  std::unique_ptr<control::OnlineReference> spare_online_;
  std::unique_ptr<control::OnlineClik> spare_clik_;
  std::size_t next_command_ = 0;
  std::size_t next_input_ = 0;                                 // of scenario_.inputs
  std::optional<Eigen::Quaterniond> last_target_orientation_;  // of the last target
  TeleopStatus teleop_;
  std::shared_ptr<const control::ControlLawRegistry> laws_;
  std::unique_ptr<control::Controller> controller_;
  // The full 6-D task controller an operator gets when the scenario's task leaves axes free
  // (built with the session, swapped in by TakeControl, which keeps the script's one here;
  // nullptr when the task is full already).
  std::unique_ptr<control::Controller> teleop_controller_;
  std::unique_ptr<PushArbiter> arbiter_;
  std::unique_ptr<Plant> plant_;
  control::ModelData data_;
  std::vector<ActiveWrench> wrenches_, tick_wrenches_;
  std::vector<std::string> tick_pairs_;  // contact pairs gathered over a tick's substeps
  TickRecord last_;
  std::optional<control::Reflex> reflex_;
  long tick_ = 0;
  long total_ticks_ = 0;
};

/// Where a scenario's teleoperation targets may lie: its teleop box (or the default one) within
/// the arm's reach from the shoulder (world frame, m).
control::Workspace TeleopWorkspace(const Scenario& scenario, const control::RobotModel& model);

/// Controller settings the session derives from a scenario (free joints, K_gamma) for the summary.
std::string DescribeController(const control::Controller& controller);

}  // namespace hrisim::hri
