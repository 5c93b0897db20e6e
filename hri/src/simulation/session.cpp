#include "hrisim/hri/simulation/session.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hrisim/control/joint_trajectory.h"
#include "hrisim/hri/simulation/session_input.h"
#include "scenarios/scenario_options.h"

namespace hrisim::hri {
namespace {
constexpr const char* kScriptClient = "script";  // the client id of the scenario's pushes
constexpr double kScriptPushFade = 0.5;          // s a scripted push in force fades out over
// Touching pairs ("link_4/table") a tick holds room for (more grow the lists); a pair's name of
// up to 15 characters is kept inline in its string (longer obstacle names allocate when the
// touching pairs change).
constexpr std::size_t kReservedContactPairs = 256;
}  // namespace

Session::Session(const Scenario& scenario, std::shared_ptr<const control::ControlLawRegistry> laws)
    : scenario_(scenario),
      laws_(laws ? std::move(laws) : std::make_shared<const control::ControlLawRegistry>()) {
  try {
    plant_model_ = std::make_shared<const control::RobotModel>(PlantModelOf(scenario));
  } catch (const control::ModelError& e) {
    throw ScenarioError(std::string("robot.urdf: ") + e.what());
  }
  controller_model_ = std::make_unique<control::RobotModel>(
      plant_model_->WithMassError(scenario.robot.model_mass_error));
  const control::Vector7 q0 = scenario.robot.initial_q;
  control::ForwardKinematics(*plant_model_, data_, q0);
  const Eigen::Vector3d p0 = data_.tip_pose_world.translation();
  trajectory_ = std::make_unique<control::PoseTrajectory>(
      p0, Eigen::Quaterniond(data_.tip_pose_world.linear()));
  if (scenario.trajectory.position) {
    const PositionMotion& m = *scenario.trajectory.position;
    const Eigen::Vector3d target =
        m.to ? *m.to : Eigen::Vector3d(p0 + m.delta.value_or(Eigen::Vector3d::Zero()));
    // A target beyond the arm's reach is named as written, before any point on the way to it.
    const control::ArmReach reach = control::ComputeArmReach(*plant_model_);
    const double from_shoulder = (target - reach.shoulder).norm();
    if (from_shoulder > reach.radius) {
      std::ostringstream why;
      why.precision(3);
      why << (m.to ? "trajectory.position.to" : "trajectory.position.delta") << ": the target ("
          << target.x() << ", " << target.y() << ", " << target.z()
          << ") m is out of reach: " << from_shoulder
          << " m from the shoulder (joint 2); the arm reaches " << reach.radius << " m";
      throw ScenarioError(why.str());
    }
    try {
      trajectory_->SetPositionMotion(target, m.start, m.acceleration, m.duration.value_or(0.0));
    } catch (const control::PlannerError& e) {
      throw ScenarioError(std::string("trajectory.position: ") + e.what());
    }
  }
  if (scenario.trajectory.orientation) {
    const OrientationMotion& m = *scenario.trajectory.orientation;
    try {
      trajectory_->SetOrientationMotion(m.to, m.start, m.acceleration, m.duration.value_or(0.0));
    } catch (const control::PlannerError& e) {
      throw ScenarioError(std::string("trajectory.orientation: ") + e.what());
    }
  }
  std::vector<control::Vector7> q_samples{q0};
  if (scenario.teleop) {
    // q_d from the online CLIK, one step a tick, towards the online reference.
    control::PoseReference start;
    start.position = p0;
    start.rotation = data_.tip_pose_world.linear();
    const control::Workspace workspace = TeleopWorkspace(scenario, *plant_model_);
    try {
      online_ =
          std::make_unique<control::OnlineReference>(start, scenario.teleop->limits, workspace);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(std::string("teleop: ") + e.what());
    }
    clik_ = std::make_unique<control::OnlineClik>(*plant_model_, q0);
  } else {
    // q_d follows the whole planned pose (6-D CLIK), so that the free rows (z in the paper's task)
    // also have a reference: after a push, K_q brings the tool back to its planned height.
    control::TaskSelection full_pose;
    full_pose.position = {true, true, true};
    full_pose.orientation = true;
    try {
      joints_ = std::make_unique<control::JointTrajectory>(control::JointTrajectory::Generate(
          *plant_model_, full_pose, *trajectory_, q0, scenario.duration));
    } catch (const control::PlannerError& e) {
      throw ScenarioError(std::string("trajectory: ") + e.what());
    }
    q_samples = joints_->Sample(0.1);
  }

  const control::ControllerOptions options =
      ControllerOptionsOf(scenario, *controller_model_, q_samples);
  const std::vector<std::string> known = laws_->names();
  if (std::find(known.begin(), known.end(), options.law) == known.end()) {
    throw ScenarioError("controller.type: " + options.law +
                        (options.law == "external"
                             ? " needs the DDS bridge (hrisim run and hrisim demo provide it)"
                             : " is not a known law"));
  }
  try {
    controller_ = MakeController(options);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string("controller: ") + e.what());
  }
  controller_->Reset(q0, control::Vector7::Zero());
  if (!scenario.teleop && scenario.task.rows() < 6) {
    // An operator drives all six axes (r = 1: the elbow stays compliant in the null space).
    Scenario full = scenario;
    full.task.position = {true, true, true};
    full.task.orientation = true;
    full.controller.gains.dv = control::TaskVector();  // 20 per position row, 10 per angular
    try {
      teleop_controller_ = MakeController(ControllerOptionsOf(full, *controller_model_, q_samples));
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(std::string("controller (teleoperation): ") + e.what());
    }
  }

  arbiter_ = std::make_unique<PushArbiter>(*plant_model_);
  // In start order, whatever the file's order: the arbiter's rate limit reads submission times.
  std::vector<std::size_t> order(scenario.pushes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&scenario](std::size_t a, std::size_t b) {
    return scenario.pushes[a].start < scenario.pushes[b].start;
  });
  for (const std::size_t i : order) {
    const ScriptedPush& s = scenario.pushes[i];
    Push push;
    push.link = s.link;
    push.point = s.point;
    push.force = s.force;
    push.torque = s.torque;
    push.start = s.start;
    push.duration = s.duration;
    push.profile = s.profile;
    push.source = PushSource::kScript;
    push.client_id = kScriptClient;
    const SubmitResult result = arbiter_->Submit(push, s.start);
    if (result.verdict != PushVerdict::kAccepted) {
      throw ScenarioError("pushes[" + std::to_string(i) + "]: " + result.message);
    }
  }
  const double substep = scenario.control_period / scenario.physics_substeps;
  try {
    plant_ = scenario.plant == PlantKind::kBullet
                 ? MakeBulletPlant(scenario, *plant_model_, substep)
                 : MakeIdealPlant(*plant_model_, q0);
  } catch (const std::runtime_error& e) {
    throw ScenarioError(std::string("scene: ") + e.what());
  }
  total_ticks_ = std::lround(scenario.run_time() / scenario.control_period);
  // Room for the pushes in force and an operator's reference, made here so that the ticks of a
  // live session allocate nothing (TakeControl takes the spares).
  wrenches_.reserve(kReservedPushes);
  tick_wrenches_.reserve(kReservedPushes);
  tick_pairs_.reserve(kReservedContactPairs);
  last_.contact_pairs.reserve(kReservedContactPairs);
  if (!online_) {
    try {
      spare_online_ = std::make_unique<control::OnlineReference>(
          trajectory_->Evaluate(0.0), control::MotionLimits{},
          TeleopWorkspace(scenario, *plant_model_));
      spare_clik_ = std::make_unique<control::OnlineClik>(*plant_model_, q0);
    } catch (const std::invalid_argument&) {
      spare_online_.reset();  // TakeControl builds its own (and reports why)
    }
  }
  // Before the first tick, last() is the state at t = 0: at rest at initial_q, on the planned
  // pose, with q_d(0) as the joint reference.
  last_.q = plant_->q();
  last_.dq = plant_->dq();
  control::Vector7 dq_d, ddq_d;
  if (joints_) {
    joints_->Evaluate(0.0, last_.q_d, dq_d, ddq_d);
  } else {
    last_.q_d = q0;
  }
  last_.joint_error = last_.q_d - last_.q;
  last_.position = p0;
  const control::PoseReference start = trajectory_->Evaluate(0.0);
  last_.desired_position = start.position;
  const Eigen::Quaterniond start_orientation(start.rotation);
  last_.desired_quaternion << start_orientation.w(), start_orientation.x(), start_orientation.y(),
      start_orientation.z();
  last_.position_error = last_.desired_position - p0;
  const Eigen::Quaterniond tool(data_.tip_pose_world.linear());
  last_.quaternion = Eigen::Vector4d(tool.w(), tool.x(), tool.y(), tool.z());
}

Session::~Session() = default;

bool Session::done() const { return tick_ > total_ticks_; }

double Session::time() const { return static_cast<double>(tick_) * scenario_.control_period; }

void Session::Tick() {
  const double dt = scenario_.control_period;
  // The scenario's recorded inputs due before this tick, applied as the live session applied them.
  for (; next_input_ < scenario_.inputs.size() &&
         std::llround(scenario_.inputs[next_input_].t / dt) <= tick_;
       ++next_input_) {
    ApplySessionInput(*this, scenario_.inputs[next_input_].input);
  }
  const double t = time();
  control::Reference reference;
  reference.t = t;
  if (online_) {
    // The scripted commands due by now (none once an operator took control), then one step of
    // the reference and of q_d.
    static const std::vector<TeleopCommand> kNone;
    const std::vector<TeleopCommand>& commands =
        scenario_.teleop && !teleop_.live ? scenario_.teleop->commands : kNone;
    for (; next_command_ < commands.size() && commands[next_command_].t <= t + 1e-9;
         ++next_command_) {
      const TeleopCommand& c = commands[next_command_];
      if (c.twist) {
        ApplyTwist(c.linear, c.angular, c.tool_frame, c.hold, 0);
      } else {
        ApplyTarget(c.position, c.orientation, 0);
      }
    }
    if (tick_ > 0) {
      online_->Step(t, dt);
      clik_->Step(online_->reference(), dt);
    }
    reference.pose = online_->reference();
    reference.q = clik_->q();
    reference.dq = clik_->dq();
    reference.ddq = clik_->ddq();
  } else {
    reference.pose = trajectory_->Evaluate(t);
    joints_->Evaluate(t, reference.q, reference.dq, reference.ddq);
  }
  TickRecord& r = last_;
  r.t = t;
  r.q = plant_->q();
  r.dq = plant_->dq();
  const control::ControllerOutput& out = controller_->Update(r.q, r.dq, reference);
  r.tau = out.tau;
  r.q_d = reference.q;
  r.gamma = out.gamma;
  r.joint_error = out.joint_error;
  r.position_error = out.position_error;
  r.orientation_error = out.orientation_error;
  r.saturated = out.saturated;
  r.dls_active = out.dls_active;
  r.safe_mode = out.safe_mode;
  r.new_reflex.reset();
  if (!reflex_ && controller_->reflex()) {
    reflex_ = controller_->reflex();
    reflex_->t = t;
    r.new_reflex = reflex_;
  }
  const control::ModelData& d = controller_->model_data();
  r.position = reference.pose.position - out.position_error;
  r.desired_position = reference.pose.position;
  const Eigen::Quaterniond desired(reference.pose.rotation);
  r.desired_quaternion << desired.w(), desired.x(), desired.y(), desired.z();
  const Eigen::Quaterniond quat(d.tip_pose_world.linear());
  r.quaternion << quat.w(), quat.x(), quat.y(), quat.z();

  const int substeps = scenario_.physics_substeps;
  const double h = dt / substeps;
  r.tau_ext.setZero();
  r.contact = r.tool_contact = false;
  std::size_t pairs = 0;  // this tick's, at the front of tick_pairs_, in order of appearance
  r.push_force.setZero();
  for (int s = 0; s < substeps; ++s) {
    arbiter_->Collect(t + s * h, wrenches_);
    if (s == 0) {
      tick_wrenches_ = wrenches_;
      for (const ActiveWrench& w : wrenches_) r.push_force += w.force;
      r.active_pushes = arbiter_->active_count();
    }
    plant_->Step(out.tau, wrenches_, h);
    r.tau_ext += plant_->external_torque() / substeps;
    r.contact = r.contact || plant_->in_contact();
    r.tool_contact = r.tool_contact || plant_->tool_in_contact();
    if (plant_->in_contact()) {
      for (const std::string& pair : plant_->contact_pairs()) {
        const auto seen = tick_pairs_.begin() + static_cast<std::ptrdiff_t>(pairs);
        if (std::find(tick_pairs_.begin(), seen, pair) != seen) continue;
        if (pairs == tick_pairs_.size()) tick_pairs_.emplace_back();
        tick_pairs_[pairs++].assign(pair);
      }
    }
  }
  // The record's list changes (and may allocate) only when the pairs do.
  if (pairs != r.contact_pairs.size() ||
      !std::equal(r.contact_pairs.begin(), r.contact_pairs.end(), tick_pairs_.begin())) {
    r.contact_pairs.assign(tick_pairs_.begin(),
                           tick_pairs_.begin() + static_cast<std::ptrdiff_t>(pairs));
  }
  ++tick_;
}

std::unique_ptr<control::Controller> Session::MakeController(
    const control::ControllerOptions& options) const {
  const control::ControllerOptions resolved = control::ResolveControllerOptions(options);
  return std::make_unique<control::Controller>(
      *controller_model_, resolved, laws_->Make(resolved.law, *controller_model_, resolved));
}

void Session::TakeControl() {
  if (teleop_.live) return;
  teleop_.live = true;
  // The scenario's pushes end with its script: those to come are dropped, those in force fade out;
  // people's pushes go on.
  arbiter_->FadeOutClient(kScriptClient, tick_ > 0 ? last_.t : 0.0, kScriptPushFade);
  if (online_) return;  // a teleoperation scenario: its commands end (Tick reads teleop_.live)
  // The reference of the last tick, which the next tick's Step advances from; on the axes the
  // scenario's task leaves free the tool's measured pose and velocity stand in for it (the plan
  // says nothing there, and the operator's 6-D task must not start with an error on them).
  const double t = tick_ > 0 ? last_.t : 0.0;
  control::PoseReference moving = trajectory_->Evaluate(t);
  const control::Vector7 q = plant_->q(), dq = plant_->dq();
  control::ForwardKinematicsVelocity(*plant_model_, data_, q, dq);
  const control::TaskSelection& task = controller_->options().task;
  for (int i = 0; i < 3; ++i) {
    if (task.position[i]) continue;
    moving.position[i] = data_.tip_pose_world.translation()[i];
    moving.velocity[i] = data_.tip_twist[i];
    moving.acceleration[i] = 0.0;
  }
  if (!task.orientation) {
    moving.rotation = data_.tip_pose_world.linear();
    moving.angular_velocity = data_.tip_twist.tail<3>();
    moving.angular_acceleration.setZero();
  }
  // The spares built with the session, never stepped, are in the state a fresh reference and
  // CLIK would have after Continue (which sets all of it from `moving`, q and dq), so taking them
  // changes no number; a non-finite reference (which Continue ignores) gets a fresh one.
  if (spare_online_ && moving.position.allFinite() && moving.rotation.allFinite()) {
    online_ = std::move(spare_online_);
  } else {
    online_ = std::make_unique<control::OnlineReference>(moving, control::MotionLimits{},
                                                         TeleopWorkspace(scenario_, *plant_model_));
  }
  online_->Continue(moving);
  // q_d continues from the measured joints: no joint error appears at the hand-over (a pushed
  // elbow stays where it is), and the CLIK steers q_d to the reference from there.
  if (spare_clik_) {
    clik_ = std::move(spare_clik_);
  } else {
    clik_ = std::make_unique<control::OnlineClik>(*plant_model_, q);
  }
  clik_->Continue(q, dq);
  if (teleop_controller_ && !controller_->reflex()) {
    // Its observer starts from the measured momentum; its integrators from zero. The script's
    // controller stays with the session (destroyed with it, off a live session's sim thread).
    teleop_controller_->Reset(plant_->q(), plant_->dq());
    std::swap(controller_, teleop_controller_);
  }
}

void Session::ApplyTarget(const Eigen::Vector3d& position,
                          const std::optional<Eigen::Quaterniond>& orientation, std::uint64_t id) {
  if (id != 0) TakeControl();
  if (!online_) return;
  const Eigen::Quaterniond keep(online_->reference().rotation);
  const Eigen::Quaterniond wanted =
      orientation ? orientation->normalized() : last_target_orientation_.value_or(keep);
  const std::optional<control::TargetResult> result = online_->SetTarget(position, wanted);
  if (!result) return;
  if (orientation) last_target_orientation_ = wanted;
  teleop_.target = result->position;
  teleop_.target_orientation = wanted;
  if (result->clipped) {
    ++teleop_.clipped;
    teleop_.message = result->message;
  }
  if (id != 0) {
    teleop_.last_id = id;
    ++teleop_.applied;
  }
}

void Session::ApplyTwist(const Eigen::Vector3d& linear, const Eigen::Vector3d& angular,
                         bool tool_frame, double hold, std::uint64_t id) {
  if (id != 0) TakeControl();
  if (!online_) return;
  const Eigen::Matrix3d to_world =
      tool_frame ? online_->reference().rotation : Eigen::Matrix3d::Identity();
  if (!online_->SetTwist(to_world * linear, to_world * angular, time() + hold)) return;
  teleop_.target.reset();
  teleop_.target_orientation.reset();
  if (angular.squaredNorm() > 0.0) last_target_orientation_.reset();  // turned: keep the new one
  if (id != 0) {
    teleop_.last_id = id;
    ++teleop_.applied;
  }
}

void Session::StopTeleop() {
  if (!online_ || !teleop_.live) return;
  online_->Stop();
  teleop_.target.reset();
  teleop_.target_orientation.reset();
}

namespace {
// The wrist centre stays within this fraction of its full stretch from the shoulder: the elbow
// keeps a bend of at least 36 degrees (the reference brakes to a stop at the edge; at 97 % a
// 0.25 m/s twist outwards asks joint 4 for more than its speed limit).
constexpr double kTeleopWristReach = 0.95;
}  // namespace

control::Workspace TeleopWorkspace(const Scenario& scenario, const control::RobotModel& model) {
  control::Workspace workspace;
  workspace.box = scenario.teleop ? scenario.teleop->box : Teleop{}.box;
  const control::ArmReach arm = control::ComputeArmReach(model);
  workspace.reach_centre = arm.shoulder;
  workspace.reach_radius = arm.radius;
  workspace.wrist_in_tool = arm.wrist_in_tool;
  workspace.wrist_radius = kTeleopWristReach * arm.wrist_radius;
  return workspace;
}

std::string DescribeController(const control::Controller& controller) {
  std::ostringstream out;
  const control::ControllerOptions& options = controller.options();
  const std::string_view law = controller.law().name();
  const auto list = [&out](const auto& values) {
    out << "[";
    for (Eigen::Index i = 0; i < values.size(); ++i) out << (i ? ", " : "") << values[i];
    out << "]";
  };
  if (law == "null_space_compliance") {
    out << "free joints";
    for (int j : options.free_joints) out << " " << j + 1;
    out << ", K_gamma " << options.gains.kgamma;
  } else if (law == "cartesian_impedance") {
    const control::CartesianImpedanceGains& g = options.cartesian;
    out.precision(4);
    out << "cartesian_impedance: K ";
    list(g.stiffness);
    out << " N/m, D ";
    list(g.damping);
    out << " N s/m, Kr " << g.rotational_stiffness << " N m/rad, Dr " << g.rotational_damping
        << " N m s/rad, Kn " << g.null_stiffness << " N m/rad, Dn " << g.null_damping
        << " N m s/rad";
  } else if (law == "joint_impedance") {
    out.precision(4);
    out << "joint_impedance: K ";
    list(options.joint.stiffness);
    out << " N m/rad, D ";
    list(options.joint.damping);
    out << " N m s/rad";
  } else {
    out << law;
  }
  return out.str();
}

}  // namespace hrisim::hri
