// Drags on the picture: a grabbed link pulled by a spring towards the pointer (its push renewed on
// each move, faded out on release), or a grabbed handle of the target gizmo moving or turning
// the teleoperation target.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "request_json.h"
#include "view_geometry.h"
#include "viewer_commands.h"
#include "viewer_core.h"

namespace hrisim::net {

double DragReleaseDuration(const ViewerOptions& options, double force, double build_rate) {
  if (!(options.drag_release > 0.0)) return 0.0;
  const double longest = std::max(options.drag_release, options.drag_release_max);
  if (!(build_rate > 0.0) || !(options.drag_release_rate > 0.0) || !std::isfinite(force)) {
    return longest;
  }
  const double mirrored = 3.0 * force / build_rate;  // three times as long as the build-up
  const double rate_limited = std::numbers::pi * force / (2.0 * options.drag_release_rate);
  return std::clamp(std::max(mirrored, rate_limited), options.drag_release, longest);
}

}  // namespace hrisim::net
namespace hrisim::net::detail {

using nlohmann::json;

Reply ViewerCore::OnDrag(const CommandCall& call) {
  const json& j = call.j;
  ClientState& client = call.client;
  std::string error, phase;
  if (!(error = CheckKeys(j, {"cmd", "phase", "u", "v", "aspect"})).empty()) {
    return call.Fail(error);
  }
  if (!(error = ReadString(j, "phase", phase, true)).empty()) return call.Fail(error);
  const std::string drag_client = client.id + "/drag";
  if (phase == "end") {
    ReleaseDrag(client);
    return call.Ok({{"phase", phase}});
  }
  double u = 0.0, v = 0.0;
  if (!(error = ReadPixel(j, u, v)).empty()) return call.Fail(error);
  if (phase == "start") {
    ClientState::Drag drag;
    drag.u = u;
    drag.v = v;
    if (!(error = ReadNumber(j, "aspect", drag.aspect, false)).empty()) return call.Fail(error);
    if (!std::isfinite(drag.aspect) || drag.aspect <= 0.0) {
      return call.Fail("aspect: must be > 0");
    }
    const std::optional<PickedPoint> picked = frames_ ? frames_->Pick(u, v) : std::nullopt;
    if (!picked) return call.Fail("nothing to drag at that pixel");
    if (picked->link.rfind(kGizmoPrefix, 0) == 0) return StartGizmoDrag(call, drag, *picked);
    drag.link = picked->link;
    drag.link_index = LinkIndex(picked->link);
    if (drag.link_index < 0) return call.Fail("link: '" + picked->link + "' is not pushable");
    drag.point_link = picked->point_link;
    drag.point_world = picked->point_world;
    drag.camera = camera();
    drag.start = std::chrono::steady_clock::now();
    client.drag = drag;
    return call.Ok({{"phase", phase}, {"link", drag.link}, {"point_world", Vec(drag.point_world)}});
  }
  if (phase != "move") return call.Fail("phase: expected start, move or end");
  if (!client.drag) return call.Fail("drag: move without start");
  const ClientState::Drag& d = *client.drag;
  if (d.gizmo >= 0) return MoveGizmo(call, d, u, v);
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  if (!s) return call.Fail("no state yet");
  // The spring pulls the grabbed point (where it is now) towards the pointer.
  const double fov = frames_ ? frames_->VerticalFov() : CameraPose{}.FovY();
  const Eigen::Vector3d target = DragTarget(d.camera, fov, d.aspect, d.point_world, d.u, d.v, u, v);
  const Eigen::Vector3d current =
      s->link_poses[static_cast<std::size_t>(d.link_index)] * d.point_link;
  hri::Push push;
  push.link = d.link;
  push.point = d.point_link;
  push.force = options_.drag_stiffness * (target - current);
  push.duration = options_.drag_push_duration;
  push.start = -1.0;
  push.source = hri::PushSource::kBrowser;
  push.client_id = drag_client;
  session_.EndClient(drag_client);  // the new push replaces the previous one, never adds to it
  const hri::SubmitResult r = session_.SubmitPush(push);
  if (r.verdict != hri::PushVerdict::kAccepted) return call.Fail(r.message);
  const auto now = std::chrono::steady_clock::now();
  const double since_start = std::max(0.1, std::chrono::duration<double>(now - d.start).count());
  client.drag->build_rate = std::max(d.build_rate, push.force.norm() / since_start);
  client.drag->last_force = push.force;
  client.drag->last_move = now;
  json extra = Accepted(r);
  extra["phase"] = phase;
  extra["force"] = Vec(push.force);
  extra["target_world"] = Vec(target);
  return call.Ok(extra);
}

void ViewerCore::ReleaseDrag(ClientState& client) {
  const std::string drag_client = client.id + "/drag";
  session_.EndClient(drag_client);
  if (!client.drag) return;
  const ClientState::Drag d = *client.drag;
  client.drag.reset();
  if (d.gizmo >= 0) return;  // the target stays where the gizmo left it
  // The last move's push still acts (it lasts drag_push_duration): it is replaced by one that
  // fades from the same force to zero, so the arm is not let go of all at once.
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - d.last_move).count();
  if (d.last_force.isZero() || since >= options_.drag_push_duration ||
      !(options_.drag_release > 0.0)) {
    return;
  }
  hri::Push push;
  push.link = d.link;
  push.point = d.point_link;
  push.force = d.last_force;
  push.duration = DragReleaseDuration(options_, d.last_force.norm(), d.build_rate);
  push.profile = hri::PushProfile::kFade;
  push.start = -1.0;
  push.source = hri::PushSource::kBrowser;
  push.client_id = drag_client;
  session_.SubmitPush(push);  // a refusal (rate limit) leaves the drag ended at once
}

namespace {
constexpr const char* kGizmoHandles[] = {"move_x", "move_y", "move_z",
                                         "turn_x", "turn_y", "turn_z"};
}  // namespace

Reply ViewerCore::StartGizmoDrag(const CommandCall& call, ClientState::Drag drag,
                                 const PickedPoint& picked) {
  const std::string handle = picked.link.substr(std::string(kGizmoPrefix).size());
  drag.gizmo = -1;
  for (int h = 0; h < 6; ++h) {
    if (handle == kGizmoHandles[h]) drag.gizmo = h;
  }
  if (drag.gizmo < 0) return call.Fail("gizmo: unknown handle '" + handle + "'");
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  if (!s) return call.Fail("no state yet");
  // Grabbing the gizmo is taking control (refused while another source owns the target).
  hri::TeleopSample take;
  take.kind = hri::TeleopSample::Kind::kTakeControl;
  take.source = hri::PushSource::kBrowser;
  take.client_id = call.client.id;
  const hri::TeleopResult r = session_.SubmitTeleop(take);
  if (r.verdict != hri::TeleopVerdict::kAccepted) return call.Fail(r.message);
  drag.link = picked.link;
  drag.point_world = picked.point_world;
  drag.gizmo_centre = s->teleop.target.value_or(s->desired_position);
  drag.gizmo_orientation = s->teleop.target_orientation.value_or(s->desired_orientation);
  drag.camera = camera();
  call.client.drag = drag;
  return call.Ok({{"phase", "start"}, {"gizmo", handle}, {"point_world", Vec(picked.point_world)}});
}

Reply ViewerCore::MoveGizmo(const CommandCall& call, const ClientState::Drag& d, double u,
                            double v) {
  // The pointer in the world (the grabbed point moved in the image plane), then the part of its
  // motion the handle takes: along the arrow's axis, or the turn about the ring's axis.
  const double fov = frames_ ? frames_->VerticalFov() : CameraPose{}.FovY();
  const Eigen::Vector3d pointer =
      DragTarget(d.camera, fov, d.aspect, d.point_world, d.u, d.v, u, v);
  const Eigen::Vector3d axis = Eigen::Vector3d::Unit(d.gizmo % 3);
  Eigen::Vector3d position = d.gizmo_centre;
  Eigen::Quaterniond orientation = d.gizmo_orientation;
  if (d.gizmo < 3) {
    position += axis * axis.dot(pointer - d.point_world);
  } else {
    const Eigen::Vector3d from = d.point_world - d.gizmo_centre;
    const Eigen::Vector3d to = pointer - d.gizmo_centre;
    const Eigen::Vector3d a = from - axis * axis.dot(from), b = to - axis * axis.dot(to);
    if (a.norm() > 1e-6 && b.norm() > 1e-6) {
      const double angle = std::atan2(axis.dot(a.cross(b)), a.dot(b));
      orientation = (Eigen::AngleAxisd(angle, axis) * d.gizmo_orientation).normalized();
    }
  }
  hri::TeleopSample target;
  target.kind = hri::TeleopSample::Kind::kTarget;
  target.position = position;
  target.orientation =
      Eigen::Vector4d(orientation.w(), orientation.x(), orientation.y(), orientation.z());
  target.source = hri::PushSource::kBrowser;
  target.client_id = call.client.id;
  const hri::TeleopResult r = session_.SubmitTeleop(target);
  if (r.verdict != hri::TeleopVerdict::kAccepted) return call.Fail(r.message);
  json extra = TeleopAnswer(r);
  extra["phase"] = "move";
  extra["gizmo"] = kGizmoHandles[d.gizmo];
  extra["target"] = Vec(position);
  extra["target_orientation"] =
      json::array({orientation.w(), orientation.x(), orientation.y(), orientation.z()});
  return call.Ok(extra);
}

}  // namespace hrisim::net::detail
