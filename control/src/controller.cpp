// The controller: a law under the supervision every law gets (reflexes, the stop, torque limits).
#include "hrisim/control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "impedance_laws.h"
#include "null_space_compliance.h"

namespace hrisim::control {

Eigen::Quaterniond OrientationErrorQuaternion(const Eigen::Matrix3d& rd,
                                              const Eigen::Matrix3d& re) {
  Eigen::Quaterniond e(Eigen::Matrix3d(rd * re.transpose()));
  if (e.w() < 0.0) e.coeffs() *= -1.0;
  return e;
}

int TaskSelection::rows() const {
  return static_cast<int>(position[0]) + position[1] + position[2] + (orientation ? 3 : 0);
}

std::string DescribeReflex(const Reflex& reflex) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << reflex.name << " at sim time " << reflex.t << " s";
  if (reflex.joint >= 0) out << ", joint " << reflex.joint + 1;
  out.unsetf(std::ios::floatfield);
  out.precision(4);
  out << ": value " << reflex.value << ", limit " << reflex.limit;
  return out.str();
}

std::vector<int> TaskSelection::row_indices() const {
  std::vector<int> rows;
  for (int i = 0; i < 3; ++i) {
    if (position[i]) rows.push_back(i);
  }
  if (orientation) {
    for (int i = 3; i < 6; ++i) rows.push_back(i);
  }
  return rows;
}

double GeodesicAngle(const Eigen::Matrix3d& ra, const Eigen::Matrix3d& rb) {
  const Eigen::Quaterniond e(Eigen::Matrix3d(ra * rb.transpose()));
  return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w()));
}

ControllerOptions ResolveControllerOptions(const ControllerOptions& options) {
  ControllerOptions resolved = options;
  const int m = options.task.rows();
  const int r = kDof - m;
  if (m < 1) throw std::invalid_argument("task: at least one row is needed");
  if (!(options.period > 0.0) || !std::isfinite(options.period)) {
    throw std::invalid_argument("control period must be > 0");
  }
  std::vector<int>& free = resolved.free_joints;
  if (free.empty()) {
    for (int j = m; j < kDof; ++j) free.push_back(j);
  }
  if (static_cast<int>(free.size()) != r) {
    throw std::invalid_argument("free_joints: expected " + std::to_string(r) + " joints");
  }
  std::array<bool, kDof> is_free{};
  for (int j : free) {
    if (j < 0 || j >= kDof || is_free[j]) throw std::invalid_argument("free_joints: bad index");
    is_free[j] = true;
  }
  return resolved;
}

ControlLawRegistry::ControlLawRegistry() {
  Add("null_space_compliance", [](const RobotModel& model, const ControllerOptions& options) {
    return std::unique_ptr<ControlLaw>(new NullSpaceComplianceLaw(model, options));
  });
  Add("cartesian_impedance", [](const RobotModel& model, const ControllerOptions& options) {
    return std::unique_ptr<ControlLaw>(new CartesianImpedanceLaw(model, options));
  });
  Add("joint_impedance", [](const RobotModel& model, const ControllerOptions& options) {
    return std::unique_ptr<ControlLaw>(new JointImpedanceLaw(model, options));
  });
}

void ControlLawRegistry::Add(std::string name, ControlLawFactory factory) {
  for (auto& [known, made] : factories_) {
    if (known == name) {
      made = std::move(factory);
      return;
    }
  }
  factories_.emplace_back(std::move(name), std::move(factory));
}

std::unique_ptr<ControlLaw> ControlLawRegistry::Make(std::string_view name, const RobotModel& model,
                                                     const ControllerOptions& options) const {
  for (const auto& [known, factory] : factories_) {
    if (known == name) return factory(model, options);
  }
  std::string message = "controller.type: unknown law '" + std::string(name) + "'; known:";
  for (const auto& entry : factories_) message += " " + entry.first;
  throw std::invalid_argument(message);
}

std::vector<std::string> ControlLawRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& entry : factories_) out.push_back(entry.first);
  return out;
}

Controller::Controller(const RobotModel& model, const ControllerOptions& options)
    : Controller(model, options, nullptr) {}

Controller::Controller(const RobotModel& model, const ControllerOptions& options,
                       std::unique_ptr<ControlLaw> law)
    : model_(model),
      options_(ResolveControllerOptions(options)),
      rows_(options_.task.row_indices()),
      law_(std::move(law)) {
  if (!law_) law_ = ControlLawRegistry().Make(options_.law, model_, options_);
  Reset(Vector7::Zero(), Vector7::Zero());
}

Controller::~Controller() = default;

void Controller::Reset(const Vector7& q0, const Vector7& dq0) {
  law_->Reset(q0, dq0);
  reflex_.reset();
  holding_ = false;
  ticks_ = 0;
  saturated_time_.setZero();
  output_ = ControllerOutput();
}

namespace {
const NullSpaceComplianceLaw& PaperLaw(const ControlLaw& law) {
  const auto* paper = dynamic_cast<const NullSpaceComplianceLaw*>(&law);
  if (!paper) {
    throw std::logic_error("null-space terms exist only under null_space_compliance, not " +
                           std::string(law.name()));
  }
  return *paper;
}
}  // namespace

const Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kDof>& Controller::null_space_basis()
    const {
  return PaperLaw(*law_).null_space_basis();
}

const Eigen::Matrix<double, Eigen::Dynamic, kDof, 0, kDof, kDof>& Controller::null_space_inverse()
    const {
  return PaperLaw(*law_).null_space_inverse();
}

const NullSpaceTerms& Controller::null_space_terms() const {
  return PaperLaw(*law_).null_space_terms();
}

const ControllerOutput& Controller::Trip(Reflex reflex, const Vector7& q, const Vector7& dq) {
  if (!reflex_) {
    reflex.tick = ticks_;
    reflex_ = std::move(reflex);
    holding_ = false;
    hold_q_ = q;  // a reflex that trips at rest holds where the arm is
  }
  return Stop(q, dq);
}

const ControllerOutput& Controller::Stop(const Vector7& q, const Vector7& dq) {
  output_.safe_mode = true;
  output_.tau.setZero();  // nothing sensible can be computed from a non-finite measurement
  if (q.allFinite() && dq.allFinite()) {
    const ReflexLimits& limits = options_.reflexes;
    if (!holding_ && dq.cwiseAbs().maxCoeff() < limits.stopped_speed) {
      holding_ = true;
      // The posture of the last tick, or this one when the reflex tripped on a non-finite q.
      if (!hold_q_.allFinite()) hold_q_ = q;
    }
    if (!holding_) hold_q_ = q;
    ComputeMassMatrix(model_, data_, q);
    ComputeGravity(model_, data_, q);
    const double w = limits.stop_bandwidth;
    const Vector7 inertia = data_.mass_matrix.diagonal();
    output_.tau = data_.gravity_torque - (2.0 * w * inertia).cwiseProduct(dq);
    if (holding_) output_.tau += (w * w * inertia).cwiseProduct(hold_q_ - q);
    if (!output_.tau.allFinite()) output_.tau.setZero();
  }
  const Vector7 limit = model_.effort_limits();
  output_.saturated = (output_.tau.cwiseAbs().array() > limit.array()).any();
  output_.tau = output_.tau.cwiseMax(-limit).cwiseMin(limit);
  ++ticks_;
  return output_;
}

std::optional<Reflex> Controller::CheckJointReflexes(const Vector7& q, const Vector7& dq) const {
  const ReflexLimits& limits = options_.reflexes;
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& joint = model_.joints()[i].limits;
    if (q[i] > joint.upper - limits.position_margin) {
      return Reflex{"joint_position", i, q[i], joint.upper - limits.position_margin};
    }
    if (q[i] < joint.lower + limits.position_margin) {
      return Reflex{"joint_position", i, q[i], joint.lower + limits.position_margin};
    }
    const double speed_limit = limits.velocity_ratio * joint.velocity;
    if (std::abs(dq[i]) > speed_limit) {
      return Reflex{"joint_velocity", i, dq[i], std::copysign(speed_limit, dq[i])};
    }
  }
  return std::nullopt;
}

void Controller::Errors(const Vector7& q, const Reference& reference) {
  error_quaternion_ =
      OrientationErrorQuaternion(reference.pose.rotation, data_.tip_pose_world.linear());
  const Eigen::Quaterniond& error_q = error_quaternion_;
  output_.error_quaternion << error_q.w(), error_q.x(), error_q.y(), error_q.z();
  output_.orientation_error = 2.0 * std::atan2(error_q.vec().norm(), std::abs(error_q.w()));
  output_.position_error = reference.pose.position - data_.tip_pose_world.translation();
  output_.joint_error = reference.q - q;
}

const ControllerOutput& Controller::Update(const Vector7& q, const Vector7& dq,
                                           const Reference& reference) {
  const PoseReference& pose = reference.pose;
  const bool finite_input =
      q.allFinite() && dq.allFinite() && reference.q.allFinite() && reference.dq.allFinite() &&
      reference.ddq.allFinite() && pose.position.allFinite() && pose.velocity.allFinite() &&
      pose.acceleration.allFinite() && pose.rotation.allFinite() &&
      pose.angular_velocity.allFinite() && pose.angular_acceleration.allFinite();
  if (reflex_) return Stop(q, dq);
  if (!finite_input) {
    return Trip(Reflex{"non_finite", -1, std::numeric_limits<double>::quiet_NaN(), 0.0}, q, dq);
  }
  if (options_.reflexes.enabled) {
    if (std::optional<Reflex> tripped = CheckJointReflexes(q, dq)) {
      return Trip(std::move(*tripped), q, dq);
    }
  }
  UpdateModel(model_, data_, q, dq);
  Errors(q, reference);
  const LawInput input{
      q, dq, reference, data_, options_.period, output_.position_error, error_quaternion_};
  law_->Compute(input, output_);
  if (const char* fault = law_->fault()) {
    return Trip(Reflex{fault, -1, law_->fault_value(), law_->fault_limit()}, q, dq);
  }
  return Saturate(q, dq, output_.tau);
}

const ControllerOutput& Controller::Saturate(const Vector7& q, const Vector7& dq, Vector7 tau) {
  const double dt = options_.period;
  if (!tau.allFinite() || !output_.gamma.allFinite()) {
    return Trip(Reflex{"non_finite", -1, std::numeric_limits<double>::quiet_NaN(), 0.0}, q, dq);
  }
  const Vector7 limit = model_.effort_limits();
  const auto at_limit = (tau.cwiseAbs().array() > limit.array()).eval();
  output_.saturated = at_limit.any();
  saturated_time_ = at_limit.select(saturated_time_.array() + dt, 0.0).matrix();
  int longest = 0;
  const double longest_time = saturated_time_.maxCoeff(&longest);
  const ReflexLimits& reflexes = options_.reflexes;
  if (reflexes.enabled) {
    double position_error = 0.0;
    for (const int row : rows_) {
      if (row < 3) position_error += output_.position_error[row] * output_.position_error[row];
    }
    position_error = std::sqrt(position_error);
    if (position_error > reflexes.task_position_error) {
      return Trip(Reflex{"task_position_error", -1, position_error, reflexes.task_position_error},
                  q, dq);
    }
    if (options_.task.orientation && output_.orientation_error > reflexes.task_orientation_error) {
      return Trip(Reflex{"task_orientation_error", -1, output_.orientation_error,
                         reflexes.task_orientation_error},
                  q, dq);
    }
    if (longest_time > reflexes.saturation_time + 0.5 * dt) {
      return Trip(Reflex{"torque_saturation", longest, longest_time, reflexes.saturation_time}, q,
                  dq);
    }
  }
  tau = tau.cwiseMax(-limit).cwiseMin(limit);
  output_.tau = tau;
  output_.safe_mode = false;
  law_->Applied(tau);
  ++ticks_;
  return output_;
}

}  // namespace hrisim::control
