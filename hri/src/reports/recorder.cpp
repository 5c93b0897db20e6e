#include "hrisim/hri/reports/recorder.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "hrisim/control/robot_description.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/reports/reflex_json.h"

namespace hrisim::hri {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr std::size_t kBatch = 512;      // ticks handed to the writer thread at once
constexpr std::size_t kMaxBatches = 64;  // the most batches waiting before the run waits

double ConstrainedNorm(const Eigen::Vector3d& error, const control::TaskSelection& axes) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (axes.position[i]) sum += error[i] * error[i];
  }
  return std::sqrt(sum);
}

}  // namespace

std::vector<std::string> LogColumns() {
  std::vector<std::string> columns{"t"};
  for (const char* prefix : {"q", "dq", "qd", "tau"}) {
    for (int i = 1; i <= 7; ++i) columns.push_back(prefix + std::to_string(i));
  }
  for (const char* c : {"p_x", "p_y", "p_z", "pd_x", "pd_y", "pd_z", "quat_w", "quat_x", "quat_y",
                        "quat_z", "e_p_x", "e_p_y", "e_p_z", "e_o_geodesic"}) {
    columns.push_back(c);
  }
  for (const char* prefix : {"e_q", "gamma", "tau_ext"}) {
    for (int i = 1; i <= 7; ++i) columns.push_back(prefix + std::to_string(i));
  }
  for (const char* c : {"push_fx", "push_fy", "push_fz", "contact"}) columns.push_back(c);
  return columns;
}

RunMetrics::RunMetrics(const Scenario& scenario) : scenario_(scenario) {
  if (scenario.robot.description) {
    const control::RobotModel model =
        control::RobotModel::FromDescription(*scenario.robot.description);
    lower_ = model.lower_limits();
    upper_ = model.upper_limits();
    has_limits_ = true;
  }
}

void RunMetrics::Add(const TickRecord& r) {
  ++ticks;
  sim_time = r.t;
  const double e_p = ConstrainedNorm(r.position_error, scenario_.task);
  max_position_error = std::max(max_position_error, e_p);
  sum_sq_position_error += e_p * e_p;
  final_position_error = e_p;
  max_orientation_error = std::max(max_orientation_error, r.orientation_error);
  final_orientation_error = r.orientation_error;
  final_joint_error = r.joint_error.norm();
  const double observer = (r.gamma + r.tau_ext).norm();
  sum_sq_observer_error += std::isfinite(observer) ? observer * observer : 0.0;
  max_push_force = std::max(max_push_force, r.push_force.norm());
  contact_ticks += r.contact;
  tool_contact_ticks += r.tool_contact;
  saturated_ticks += r.saturated;
  dls_ticks += r.dls_active;
  safe_mode_ticks += r.safe_mode;
  non_finite_ticks += !(r.q.allFinite() && r.dq.allFinite() && r.tau.allFinite());
  if (has_limits_) {
    max_joint_limit_excess =
        std::max({max_joint_limit_excess, (r.q - upper_).maxCoeff(), (lower_ - r.q).maxCoeff()});
  }
  if (r.new_reflex) reflexes.push_back(*r.new_reflex);
  for (const std::string& pair : r.contact_pairs) ++contact_pair_ticks[pair];
  hash_.Add(r.q, r.dq);
}

double RunMetrics::rms_position_error() const {
  return ticks > 0 ? std::sqrt(sum_sq_position_error / static_cast<double>(ticks)) : 0.0;
}

double RunMetrics::observer_error_rms() const {
  return ticks > 0 ? std::sqrt(sum_sq_observer_error / static_cast<double>(ticks)) : 0.0;
}

std::string RunMetrics::trajectory_hash() const { return TrajectoryHash::Hex(hash_.value()); }

std::vector<Check> RunMetrics::Checks() const {
  std::vector<Check> checks;
  AddChecks(scenario_.expect, "", checks);
  AddChecks(scenario_.regression, "regression.", checks);
  long unexpected = 0;
  for (const control::Reflex& reflex : reflexes) {
    const std::vector<std::string>& allowed = scenario_.expect.allow_reflexes;
    unexpected += std::find(allowed.begin(), allowed.end(), reflex.name) == allowed.end();
  }
  checks.push_back(Check{"reflexes", 0.0, static_cast<double>(unexpected), unexpected == 0});
  return checks;
}

void RunMetrics::AddChecks(const Expectations& e, const std::string& prefix,
                           std::vector<Check>& checks) const {
  auto at_most = [&](const char* name, const std::optional<double>& limit, double value) {
    if (limit) checks.push_back(Check{prefix + name, *limit, value, value <= *limit});
  };
  auto at_least = [&](const char* name, const std::optional<double>& limit, double value) {
    if (limit) checks.push_back(Check{prefix + name, *limit, value, value >= *limit});
  };
  at_most("max_position_error", e.max_position_error, max_position_error);
  at_most("max_orientation_error_deg", e.max_orientation_error_deg,
          max_orientation_error * kRadToDeg);
  at_most("max_final_position_error", e.max_final_position_error, final_position_error);
  at_most("max_final_orientation_error_deg", e.max_final_orientation_error_deg,
          final_orientation_error * kRadToDeg);
  at_most("max_final_joint_error", e.max_final_joint_error, final_joint_error);
  at_least("min_final_joint_error", e.min_final_joint_error, final_joint_error);
  at_most("max_observer_error_rms", e.max_observer_error_rms, observer_error_rms());
  if (e.min_contact_ticks) {
    at_least("min_contact_ticks", std::optional<double>(*e.min_contact_ticks),
             static_cast<double>(tool_contact_ticks));
  }
  if (e.max_contact_ticks) {
    at_most("max_contact_ticks", std::optional<double>(*e.max_contact_ticks),
            static_cast<double>(tool_contact_ticks));
  }
}

Recorder::Recorder(const Scenario& scenario, const std::string& out_dir)
    : scenario_(scenario), out_dir_(out_dir), buffer_(1 << 20), metrics_(scenario) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw OutputError("--out " + out_dir + ": cannot create the folder: " + ec.message());
  std::filesystem::remove(std::filesystem::path(out_dir) / "summary.json", ec);
  const std::string path = (std::filesystem::path(out_dir) / "log.csv").string();
  log_ = std::fopen(path.c_str(), "w");
  if (log_ == nullptr) {
    throw OutputError(path + ": cannot be written: " + std::strerror(errno));
  }
  std::setvbuf(log_, buffer_.data(), _IOFBF, buffer_.size());
  std::string header;
  for (const std::string& c : LogColumns()) header += (header.empty() ? "" : ",") + c;
  header += "\n";
  WriteOrThrow(header.data(), header.size());
  pending_.reserve(kBatch);
  writer_ = std::thread([this] { WriterLoop(); });
}

Recorder::~Recorder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (writer_.joinable()) writer_.join();
  if (log_ != nullptr) std::fclose(log_);
}

void Recorder::WriterLoop() {
  while (true) {
    std::vector<TickRecord> batch;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return closing_ || !batches_.empty(); });
      if (batches_.empty()) return;  // closing and drained
      batch = std::move(batches_.front());
      batches_.pop_front();
    }
    changed_.notify_all();  // room for the sim thread
    try {
      for (const TickRecord& r : batch) WriteRow(r);
    } catch (const OutputError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (write_error_.empty()) write_error_ = e.what();
      batches_.clear();
    }
  }
}

void Recorder::FlushPending() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!write_error_.empty()) throw OutputError(write_error_);
  // Back-pressure: a writer that falls far behind makes the run wait instead of filling memory.
  changed_.wait(lock, [this] { return batches_.size() < kMaxBatches || !write_error_.empty(); });
  batches_.push_back(std::move(pending_));
  pending_ = std::vector<TickRecord>();
  pending_.reserve(kBatch);
  lock.unlock();
  changed_.notify_all();
}

void Recorder::WriteOrThrow(const char* data, std::size_t size) {
  if (std::fwrite(data, 1, size, log_) != size || std::ferror(log_)) {
    throw OutputError((std::filesystem::path(out_dir_) / "log.csv").string() +
                      ": write failed: " + std::strerror(errno));
  }
}

void Recorder::Record(const TickRecord& r) {
  metrics_.Add(r);
  pending_.push_back(r);
  if (pending_.size() >= kBatch) FlushPending();
}

void Recorder::WriteRow(const TickRecord& r) {
  char line[4096];
  char* const end = line + sizeof line;
  char* p = std::to_chars(line, end, r.t, std::chars_format::fixed, 4).ptr;
  auto add = [&](double v) {  // 9 significant digits, as %.9g, without printf's cost
    *p++ = ',';
    p = std::to_chars(p, end, v, std::chars_format::general, 9).ptr;
  };
  auto add7 = [&](const control::Vector7& v) {
    for (int i = 0; i < 7; ++i) add(v[i]);
  };
  add7(r.q);
  add7(r.dq);
  add7(r.q_d);
  add7(r.tau);
  for (int i = 0; i < 3; ++i) add(r.position[i]);
  for (int i = 0; i < 3; ++i) add(r.desired_position[i]);
  for (int i = 0; i < 4; ++i) add(r.quaternion[i]);
  for (int i = 0; i < 3; ++i) add(r.position_error[i]);
  add(r.orientation_error);
  add7(r.joint_error);
  add7(r.gamma);
  add7(r.tau_ext);
  for (int i = 0; i < 3; ++i) add(r.push_force[i]);
  *p++ = ',';
  *p++ = r.contact ? '1' : '0';
  *p++ = '\n';
  WriteOrThrow(line, static_cast<std::size_t>(p - line));
}

void Recorder::CloseLog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!write_error_.empty() && log_ == nullptr) throw OutputError(write_error_);
  }
  if (log_ == nullptr) return;
  const std::string log_path = (std::filesystem::path(out_dir_) / "log.csv").string();
  if (!pending_.empty()) FlushPending();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (writer_.joinable()) writer_.join();
  if (!write_error_.empty()) {
    std::fclose(log_);
    log_ = nullptr;
    throw OutputError(write_error_);
  }
  const bool flushed = std::fflush(log_) == 0 && !std::ferror(log_);
  const int flush_errno = errno;
  const bool closed = std::fclose(log_) == 0;
  const int close_errno = errno;
  log_ = nullptr;
  if (!flushed || !closed) {
    write_error_ =
        log_path + ": write failed: " + std::strerror(!flushed ? flush_errno : close_errno);
    throw OutputError(write_error_);
  }
}

void Recorder::AddSummarySection(const std::string& key, const std::string& json) {
  if (!nlohmann::json::accept(json)) {
    throw std::invalid_argument("summary section " + key + ": not JSON");
  }
  for (const auto& section : sections_) {
    if (section.first == key) throw std::invalid_argument("summary section " + key + ": taken");
  }
  sections_.emplace_back(key, json);
}

bool Recorder::Finish(double wall_time_s, const PushCounters& pushes,
                      const std::string& controller_info) {
  CloseLog();  // throws again when the log failed before

  const std::vector<Check> checks = metrics_.Checks();
  bool passed = true;
  nlohmann::json check_list = nlohmann::json::array();
  for (const Check& c : checks) {
    passed = passed && c.passed;
    check_list.push_back(
        {{"name", c.name}, {"limit", c.limit}, {"value", c.value}, {"passed", c.passed}});
  }
  const RunMetrics& m = metrics_;
  nlohmann::json rejected = nlohmann::json::object();
  for (int v = 1; v < static_cast<int>(PushVerdict::kCount); ++v) {
    rejected[VerdictName(static_cast<PushVerdict>(v))] = pushes.rejected[v];
  }
  nlohmann::json reflex_list = nlohmann::json::array();
  for (const control::Reflex& reflex : metrics_.reflexes)
    reflex_list.push_back(ReflexToJson(reflex));
  nlohmann::json summary = {
      {"scenario", scenario_.name},
      {"passed", passed},
      {"sim_time_s", m.sim_time},
      {"wall_time_s", wall_time_s},
      {"realtime_factor", wall_time_s > 0.0 ? m.sim_time / wall_time_s : 0.0},
      {"control_ticks", m.ticks},
      {"max_position_error_m", m.max_position_error},
      {"rms_position_error_m", m.rms_position_error()},
      {"max_orientation_error_deg", m.max_orientation_error * kRadToDeg},
      {"final_position_error_m", m.final_position_error},
      {"final_orientation_error_deg", m.final_orientation_error * kRadToDeg},
      {"final_joint_error_norm_rad", m.final_joint_error},
      {"observer_error_rms_nm", m.observer_error_rms()},
      {"max_push_force_n", m.max_push_force},
      {"pushes_applied", pushes.applied},
      {"pushes_rejected", pushes.rejected_total()},
      {"pushes_rejected_by_reason", rejected},
      {"pushes_force_clamped", pushes.force_clamped},
      {"contact_ticks", m.contact_ticks},
      {"tool_contact_ticks", m.tool_contact_ticks},
      {"contact_pairs", m.contact_pair_ticks},
      {"saturated_ticks", m.saturated_ticks},
      {"dls_ticks", m.dls_ticks},
      {"safe_mode_ticks", m.safe_mode_ticks},
      {"reflexes", reflex_list},
      {"plant", scenario_.plant == PlantKind::kBullet ? "bullet" : "ideal"},
      {"controller", controller_info},
      {"trajectory_hash", m.trajectory_hash()},
      {"checks", check_list},
  };
  for (const auto& [key, json] : sections_) summary[key] = nlohmann::json::parse(json);
  const std::filesystem::path final_path = std::filesystem::path(out_dir_) / "summary.json";
  const std::filesystem::path temp_path = std::filesystem::path(out_dir_) / ".summary.json.tmp";
  {
    // Written to a temporary file, flushed to the disk, then renamed: a reader never sees a
    // partial summary, and a full disk leaves none.
    const std::string text = summary.dump(2) + "\n";
    std::FILE* out = std::fopen(temp_path.c_str(), "w");
    if (out == nullptr) {
      throw OutputError(final_path.string() + ": cannot be written: " + std::strerror(errno));
    }
    int error = 0;  // the first failure's errno
    auto check = [&error](bool done) {
      if (!done && error == 0) error = errno != 0 ? errno : EIO;
      return done;
    };
    errno = 0;
    bool ok = check(std::fwrite(text.data(), 1, text.size(), out) == text.size());
    ok = ok && check(std::fflush(out) == 0);
    ok = ok && check(fsync(fileno(out)) == 0);
    ok = check(std::fclose(out) == 0) && ok;
    if (!ok) {
      std::error_code ec;
      std::filesystem::remove(temp_path, ec);
      throw OutputError(final_path.string() + ": write failed: " + std::strerror(error));
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp_path, final_path, ec);
  if (ec) {
    std::filesystem::remove(temp_path, ec);
    throw OutputError(final_path.string() + ": cannot be written: " + ec.message());
  }
  return passed;
}

}  // namespace hrisim::hri
