// The plot history of the viewer (GET /api/history): the newest snapshot's errors and torques
// sampled at the state rate over the last history_seconds of the current run.
#include <nlohmann/json.hpp>

#include "request_json.h"
#include "viewer_core.h"

namespace hrisim::net::detail {

using nlohmann::json;

void ViewerCore::SampleHistory() {
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  if (!s) return;
  std::lock_guard<std::mutex> lock(history_mutex_);
  if (s->sequence == history_sequence_) return;
  history_sequence_ = s->sequence;
  const bool new_run = s->scenario != history_scenario_ || s->restarts != history_restarts_ ||
                       (!history_.empty() && s->sim_time < history_.back().t);
  if (new_run) {
    history_.clear();
    history_scenario_ = s->scenario;
    history_restarts_ = s->restarts;
  }
  if (!history_.empty() && s->sim_time <= history_.back().t) return;  // paused: nothing new
  HistorySample h;
  h.t = s->sim_time;
  h.position_error = s->position_error;
  h.orientation_error = s->orientation_error;
  h.joint_error_norm = s->joint_error_norm;
  h.gamma = s->gamma;
  h.tau_ext = s->tau_ext;
  h.pushing = !s->pushes.empty();
  history_.push_back(h);
  while (history_.front().t < h.t - options_.history_seconds) history_.pop_front();
}

std::string ViewerCore::HistoryJson() const {
  json t = json::array(), pos = json::array(), ori = json::array(), joint = json::array(),
       gamma = json::array(), tau = json::array(), pushing = json::array();
  std::string scenario;
  std::uint64_t restarts = 0, sequence = 0;
  {
    std::lock_guard<std::mutex> lock(history_mutex_);
    scenario = history_scenario_;
    restarts = history_restarts_;
    sequence = history_sequence_;
    for (const HistorySample& h : history_) {
      t.push_back(h.t);
      pos.push_back(h.position_error);
      ori.push_back(h.orientation_error);
      joint.push_back(h.joint_error_norm);
      gamma.push_back(Vec7(h.gamma));
      tau.push_back(Vec7(h.tau_ext));
      pushing.push_back(h.pushing);
    }
  }
  return json{{"scenario", scenario},
              {"restarts", restarts},
              {"sequence", sequence},
              {"seconds", options_.history_seconds},
              {"t", t},
              {"position_error", pos},
              {"orientation_error", ori},
              {"joint_error_norm", joint},
              {"gamma", gamma},
              {"tau_ext", tau},
              {"pushing", pushing}}
      .dump();
}

}  // namespace hrisim::net::detail
