#include "fake_frame_source.h"

#include <turbojpeg.h>

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

namespace hrisim::net::testing {
namespace {

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void Disc(std::vector<unsigned char>& rgb, int w, int h, double cx, double cy, double r,
          const unsigned char colour[3]) {
  for (int y = std::max(0, static_cast<int>(cy - r));
       y <= std::min(h - 1, static_cast<int>(cy + r)); ++y) {
    for (int x = std::max(0, static_cast<int>(cx - r));
         x <= std::min(w - 1, static_cast<int>(cx + r)); ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
        for (int c = 0; c < 3; ++c) rgb[3 * (y * w + x) + c] = colour[c];
      }
    }
  }
}

void Line(std::vector<unsigned char>& rgb, int w, int h, double x0, double y0, double x1, double y1,
          double r, const unsigned char colour[3]) {
  const int steps = static_cast<int>(std::hypot(x1 - x0, y1 - y0)) + 1;
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    Disc(rgb, w, h, x0 + t * (x1 - x0), y0 + t * (y1 - y0), r, colour);
  }
}

}  // namespace

std::vector<unsigned char> EncodeJpeg(const std::vector<unsigned char>& rgb, int width, int height,
                                      int quality) {
  tjhandle handle = tjInitCompress();
  if (!handle) throw std::runtime_error("tjInitCompress failed");
  unsigned char* out = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(handle, rgb.data(), width, 0, height, TJPF_RGB, &out, &size,
                             TJSAMP_420, quality, 0);
  std::vector<unsigned char> jpeg;
  if (rc == 0) jpeg.assign(out, out + size);
  tjFree(out);
  tjDestroy(handle);
  if (rc != 0) throw std::runtime_error("tjCompress2 failed");
  return jpeg;
}

FakeFrameSource::FakeFrameSource(const hri::LiveSession* session, int width, int height, bool noise)
    : session_(session), width_(width), height_(height), noise_(noise) {}

std::vector<unsigned char> FakeFrameSource::Draw(const hri::Snapshot* s, std::uint64_t sequence,
                                                 int w, int h) const {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3);
  if (noise_) {
    std::mt19937 rng(static_cast<unsigned>(sequence));
    for (auto& b : rgb) b = static_cast<unsigned char>(rng());
    return rgb;
  }
  for (int y = 0; y < h; ++y) {  // a soft vertical gradient
    for (int x = 0; x < w; ++x) {
      unsigned char* p = &rgb[3 * (y * w + x)];
      p[0] = static_cast<unsigned char>(30 + 40 * y / h);
      p[1] = static_cast<unsigned char>(36 + 44 * y / h);
      p[2] = static_cast<unsigned char>(48 + 50 * y / h);
    }
  }
  const unsigned char table[3] = {120, 100, 80};
  const double scale = h / 1.2, ox = w * 0.35, oy = h * 0.85;
  for (int y = static_cast<int>(oy); y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) rgb[3 * (y * w + x) + c] = table[c];
    }
  }
  // A phase bar at the top that moves with every frame, so successive frames differ.
  const unsigned char bar[3] = {90, 200, 255};
  Line(rgb, w, h, 0, 3, static_cast<double>(sequence % 60) / 60.0 * w, 3, 2, bar);
  if (!s) return rgb;
  CameraPose cam;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cam = camera_;
  }
  const Eigen::Vector3d right(-std::sin(cam.azimuth), std::cos(cam.azimuth), 0.0);
  auto project = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(ox + scale * p.dot(right), oy - scale * p.z());
  };
  Eigen::Vector2d prev = project(Eigen::Vector3d::Zero());
  const unsigned char arm[3] = {255, 140, 40}, joint[3] = {240, 240, 240};
  for (std::size_t i = 0; i < s->link_poses.size(); ++i) {
    const Eigen::Vector2d next = project(s->link_poses[i].translation());
    Line(rgb, w, h, prev.x(), prev.y(), next.x(), next.y(), 4, arm);
    Disc(rgb, w, h, next.x(), next.y(), 5, joint);
    prev = next;
  }
  const Eigen::Vector2d tip = project(s->tool_pose.translation());
  Line(rgb, w, h, prev.x(), prev.y(), tip.x(), tip.y(), 2, joint);
  const unsigned char push[3] = {255, 60, 60};
  for (const hri::PushView& p : s->pushes) {
    const Eigen::Vector2d a = project(p.point_world);
    const Eigen::Vector2d b = project(p.point_world + 0.005 * p.force_world);
    Line(rgb, w, h, a.x(), a.y(), b.x(), b.y(), 2, push);
  }
  return rgb;
}

std::shared_ptr<const EncodedFrame> FakeFrameSource::Latest() const {
  const double now = WallSeconds();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (latest_ && now - last_wall_ < min_interval_) return latest_;
  }
  std::shared_ptr<const hri::Snapshot> s = session_ ? session_->Latest() : nullptr;
  std::uint64_t sequence = 0;
  int width = 0, height = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (latest_ && now - last_wall_ < min_interval_) return latest_;
    sequence = latest_ ? latest_->sequence + 1 : 1;
    last_wall_ = now;
    width = width_;
    height = height_;
  }
  auto frame = std::make_shared<EncodedFrame>();
  frame->jpeg = EncodeJpeg(Draw(s.get(), sequence, width, height), width, height);
  frame->sim_time = s ? s->sim_time : 0.0;
  frame->capture_time = now;
  frame->sequence = sequence;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!latest_ || latest_->sequence < sequence) latest_ = frame;
  return latest_;
}

void FakeFrameSource::SetCamera(const CameraPose& camera) {
  std::lock_guard<std::mutex> lock(mutex_);
  camera_ = camera;
}

void FakeFrameSource::SetViewport(int width, int height) {
  std::lock_guard<std::mutex> lock(mutex_);
  width_ = width;
  height_ = height;
}

CameraPose FakeFrameSource::camera() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return camera_;
}

void FakeFrameSource::SetPickAnswer(std::optional<PickedPoint> answer) {
  std::lock_guard<std::mutex> lock(mutex_);
  pick_ = std::move(answer);
}

std::optional<PickedPoint> FakeFrameSource::Pick(double /*u*/, double /*v*/) const {
  ++picks_;
  std::optional<PickedPoint> answer;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    answer = pick_;
  }
  if (!answer || !session_) return answer;
  std::shared_ptr<const hri::Snapshot> s = session_->Latest();
  const int index = answer->link == "tool" ? 6 : answer->link.back() - '1';
  if (s && index >= 0 && index < 7) {
    answer->point_world = s->link_poses[static_cast<std::size_t>(index)] * answer->point_link;
  }
  return answer;
}

}  // namespace hrisim::net::testing
