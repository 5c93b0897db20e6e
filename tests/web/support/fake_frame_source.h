// A FrameSource for tests: small JPEG side views of the arm (link origins as a stick figure) made
// on demand at up to 30 fps (SetFrameRate changes it) from the session's snapshots, and a fixed
// pick answer.
#pragma once

#include <atomic>
#include <mutex>
#include <utility>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"

namespace hrisim::net::testing {

class FakeFrameSource : public FrameSource {
 public:
  /// `session` may be null (a plain coloured picture); `noise` makes large, incompressible frames.
  explicit FakeFrameSource(const hri::LiveSession* session, int width = 320, int height = 240,
                           bool noise = false);
  std::shared_ptr<const EncodedFrame> Latest() const override;
  void SetCamera(const CameraPose& camera) override;
  /// The frames to come have this size (no limits here: the viewer checks them).
  void SetViewport(int width, int height) override;
  std::optional<PickedPoint> Pick(double u, double v) const override;

  /// Every pick answers this link and point (link frame); nullopt: nothing is ever hit.
  void SetPickAnswer(std::optional<PickedPoint> answer);
  /// The last camera set through SetCamera.
  CameraPose camera() const;
  /// The size of the frames to come, pixels.
  std::pair<int, int> size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {width_, height_};
  }
  /// Number of Pick calls so far.
  int pick_count() const { return picks_; }
  /// Frames to come are made at most `hz` times a second (30 until set), on demand.
  void SetFrameRate(double hz) {
    std::lock_guard<std::mutex> lock(mutex_);
    min_interval_ = 1.0 / hz;
  }

 private:
  std::vector<unsigned char> Draw(const hri::Snapshot* snapshot, std::uint64_t sequence, int w,
                                  int h) const;

  const hri::LiveSession* session_;
  int width_, height_;
  bool noise_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const EncodedFrame> latest_;
  mutable double last_wall_ = 0.0;
  double min_interval_ = 1.0 / 30.0;  ///< s between two frames at least
  CameraPose camera_;
  std::optional<PickedPoint> pick_;
  mutable std::atomic<int> picks_{0};
};

/// Encodes an RGB image (row-major, 3 bytes a pixel) as a JPEG.
std::vector<unsigned char> EncodeJpeg(const std::vector<unsigned char>& rgb, int width, int height,
                                      int quality = 85);

}  // namespace hrisim::net::testing
