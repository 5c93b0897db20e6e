// The headless renderer against an independent oracle: a ray cast through the same OBJ meshes
// placed by the model's forward kinematics; picking, the table and obstacles, arrows, JPEG,
// threads, resizing, the ghost, the gizmo, package meshes and the projection (the picture's shadows
// and smoothing: renderer_picture_test.cpp).
#include "renderer_fixture.h"

namespace hrisim::render {
namespace {

using namespace render_test;  // NOLINT: the oracle, the fixture and the picture helpers

TEST_F(RendererTest, DescribesItsContext) {
  EXPECT_FALSE(renderer_->gl_description().empty());
  std::cout << "renderer: " << renderer_->gl_description() << "\n";
}

TEST_F(RendererTest, ToolTipAndElbowAreRobotPixelsWhereKinematicsPutsThem) {
  const Eigen::Vector3d tool_point = scene_.tool_pose * Eigen::Vector3d(0, 0, -0.01);
  const Eigen::Vector3d elbow = scene_.link_poses[3].translation();
  for (const Camera& camera : {Camera{}, FrontLeft(), FrontRight()}) {
    ExpectPickMatchesOracle(tool_point, camera, 6, "tool tip");
  }
  ExpectPickMatchesOracle(elbow, FrontRight(), 2, "elbow from +y: link_3's housing in front");
  ExpectPickMatchesOracle(elbow, FrontLeft(), 3, "elbow from -y: link_4");
}

TEST_F(RendererTest, ElbowPickGivesLink4AndItsSurfacePoint) {
  const Camera camera = FrontLeft();
  renderer_->Draw(scene_, camera);
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), camera);
  const PickResult pick = renderer_->Pick(x, y);
  ASSERT_TRUE(pick.hit);
  EXPECT_EQ(pick.link_index, 3);
  // Link_4's housing: a cylinder of radius 0.06 along y from y = -0.094 to 0 (link frame); seen
  // through its axis from -y, the point lies on its end disk or on its side.
  const Eigen::Vector3d p = pick.point_link;
  const double radial = std::hypot(p.x(), p.z());
  const double to_disk = std::abs(p.y() + 0.094) + std::max(0.0, radial - 0.06);
  const double to_side = std::abs(radial - 0.06);
  EXPECT_LT(std::min(to_disk, to_side), 0.02) << p.transpose();
}

TEST_F(RendererTest, BackgroundTableAndObstacle) {
  const Camera camera = FrontRight();
  renderer_->Draw(scene_, camera);
  EXPECT_FALSE(renderer_->Pick(2, 2).hit);
  EXPECT_FALSE(renderer_->Pick(-1, 10).hit);
  EXPECT_FALSE(renderer_->Pick(640, 10).hit);
  // The table top in front of the robot, and the box obstacle's top face.
  const auto [tx, ty] = PixelOf(Eigen::Vector3d(0.9, -0.4, 0.0), camera);
  const PickResult table = renderer_->Pick(tx, ty);
  ASSERT_TRUE(table.hit);
  EXPECT_EQ(table.link_index, -2);
  EXPECT_NEAR(table.point_world.z(), 0.0, 0.01);
  const auto [bx, by] = PixelOf(Eigen::Vector3d(0.55, 0.35, 0.16), camera);
  const PickResult box = renderer_->Pick(bx, by);
  ASSERT_TRUE(box.hit);
  EXPECT_EQ(box.link_index, -2);
  EXPECT_NEAR(box.point_world.z(), 0.16, 0.01);
  // The base, picked through its side facing the camera.
  const Eigen::Vector3d base_side =
      Eigen::Vector3d(std::cos(0.6), std::sin(0.6), 0) * 0.081 + Eigen::Vector3d(0, 0, 0.05);
  const auto [sx, sy] = PixelOf(base_side, camera);
  const PickResult base = renderer_->Pick(sx, sy);
  ASSERT_TRUE(base.hit);
  EXPECT_EQ(base.link_index, -1);
  EXPECT_LT((base.point_world - base_side).norm(), 0.02);
}

TEST_F(RendererTest, PushDrawsAnArrowAlongItsForce) {
  const Camera camera = FrontLeft();
  std::vector<unsigned char> without, with;
  renderer_->Draw(scene_, camera);
  renderer_->ReadRgb(without);
  SceneArrow push;
  push.point = scene_.link_poses[3].translation() + Eigen::Vector3d(0, 0, 0.06);
  push.force = Eigen::Vector3d(0, 0, -40);  // 40 N down: a 0.4 m arrow (capped)
  scene_.arrows.push_back(push);
  renderer_->Draw(scene_, camera);
  renderer_->ReadRgb(with);
  const Eigen::Vector3d tail = push.point + Eigen::Vector3d(0, 0, 0.4);
  int changed = 0, red = 0, samples = 0;
  for (double s = 0.05; s < 0.85; s += 0.05, ++samples) {  // along the shaft
    const auto [x, y] = PixelOf(tail + s * (push.point - tail), camera);
    const auto a = Rgb(without, x, y), b = Rgb(with, x, y);
    changed += std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 60;
    red += b[0] > 100 && b[0] > 3 * b[1] && b[0] > 3 * b[2];
    EXPECT_FALSE(renderer_->Pick(x, y).hit);  // arrows are not pickable
  }
  EXPECT_GE(changed, samples - 1);
  EXPECT_GE(red, samples - 1);
  // Away from the arrow nothing changed.
  const auto [fx, fy] = PixelOf(Eigen::Vector3d(0.9, -0.4, 0.0), camera);
  EXPECT_EQ(Rgb(without, fx, fy), Rgb(with, fx, fy));
}

TEST_F(RendererTest, JpegDecodesToTheRightSizeAndSavesAPicture) {
  // A short motion for the tool's path, a push, the default camera: the picture to look at.
  control::ModelData data;
  for (int k = 0; k <= 20; ++k) {
    control::Vector7 q = q_;
    q[0] = 0.02 * k;
    control::ForwardKinematics(*model_, data, q);
    scene_.time = 0.1 * k;
    scene_.tool_pose = data.tip_pose_world;
    scene_.link_poses = data.link_pose_world;
    scene_.path.push_back(data.tip_pose_world.translation());
    renderer_->Draw(scene_, Camera{});
  }
  SceneArrow push;
  push.point = scene_.link_poses[3] * Eigen::Vector3d(0, 0, 0.12) + Eigen::Vector3d(0, -0.06, 0);
  push.force = Eigen::Vector3d(0, 25, 0);
  scene_.arrows = {push};
  renderer_->Draw(scene_, Camera{});
  const Frame frame = renderer_->EncodeJpeg();
  EXPECT_EQ(frame.sequence, 42u);
  EXPECT_DOUBLE_EQ(frame.sim_time, 2.0);
  ASSERT_GT(frame.jpeg.size(), 1000u);
  EXPECT_LT(frame.jpeg.size(), 200000u);

  tjhandle handle = tjInitDecompress();
  ASSERT_NE(handle, nullptr);
  int w = 0, h = 0, subsampling = 0, colourspace = 0;
  ASSERT_EQ(tjDecompressHeader3(handle, frame.jpeg.data(), frame.jpeg.size(), &w, &h, &subsampling,
                                &colourspace),
            0);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_EQ(subsampling, TJSAMP_420);
  std::vector<unsigned char> decoded(static_cast<size_t>(w) * h * 3);
  ASSERT_EQ(tjDecompress2(handle, frame.jpeg.data(), frame.jpeg.size(), decoded.data(), w, 0, h,
                          TJPF_RGB, 0),
            0);
  tjDestroy(handle);
  std::vector<unsigned char> rgb;
  renderer_->ReadRgb(rgb);
  ASSERT_EQ(rgb.size(), decoded.size());
  double error = 0;
  for (size_t i = 0; i < rgb.size(); ++i) error += std::abs(rgb[i] - decoded[i]);
  EXPECT_LT(error / static_cast<double>(rgb.size()), 6.0) << "JPEG upside down or wrong";

  std::filesystem::create_directories(kOutputDir);
  std::ofstream(kOutputDir + "/render.jpg", std::ios::binary)
      .write(reinterpret_cast<const char*>(frame.jpeg.data()),
             static_cast<std::streamsize>(frame.jpeg.size()));
  WritePng(kOutputDir + "/render.png", decoded, 640, 480);  // what the JPEG holds
  renderer_->Draw(scene_, FrontLeft());
  renderer_->ReadRgb(rgb);
  WritePng(kOutputDir + "/render_front_left.png", rgb, 640, 480);
  std::cout << "wrote " << kOutputDir << "/render.jpg (" << frame.jpeg.size() << " bytes), "
            << renderer_->last_triangle_count() << " triangles\n";
}

// The demo's layout: a renderer created, used and destroyed on its own thread, while another
// renderer lives on this one; then a second renderer on this thread (contexts switch per call).
TEST_F(RendererTest, RenderersOnTheirOwnThreadsAndSideBySide) {
  Frame frame;
  std::string error;
  std::thread worker([&] {
    RenderOptions options = Lwr4Options();
    options.width = 320;
    options.height = 240;
    auto own = Renderer::Create(options, &error);
    if (!own) return;
    own->Draw(scene_, Camera{});
    frame = own->EncodeJpeg();
  });
  worker.join();
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(frame.width, 320);
  EXPECT_GT(frame.jpeg.size(), 1000u);

  auto second = Renderer::Create(Lwr4Options(), &error);
  ASSERT_NE(second, nullptr) << error;
  const Camera camera = FrontLeft();
  second->Draw(scene_, Camera{});
  renderer_->Draw(scene_, camera);
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), camera);
  EXPECT_EQ(renderer_->Pick(x, y).link_index, 3);
  EXPECT_GT(second->EncodeJpeg().jpeg.size(), 1000u);
  EXPECT_EQ(renderer_->Pick(x, y).link_index, 3);
}

// A renderer of its own with `options`; nullptr (and a test failure) when it cannot be made.

TEST_F(RendererTest, ResizeChangesThePictureAndPickingFollows) {
  auto renderer = MakeRenderer(Lwr4Options());
  ASSERT_TRUE(renderer);
  const Camera camera = FrontLeft();
  renderer->Draw(scene_, camera);
  renderer->Resize(1024, 576);
  EXPECT_EQ(renderer->width(), 1024);
  EXPECT_EQ(renderer->height(), 576);
  EXPECT_FALSE(renderer->Pick(10, 10).hit);  // nothing drawn at this size yet
  renderer->Draw(scene_, camera);
  std::vector<unsigned char> rgb;
  renderer->ReadRgb(rgb);
  EXPECT_EQ(rgb.size(), 1024u * 576u * 3u);
  const Frame frame = renderer->EncodeJpeg();
  EXPECT_EQ(frame.width, 1024);
  EXPECT_EQ(frame.height, 576);
  tjhandle handle = tjInitDecompress();
  int w = 0, h = 0, subsampling = 0, colourspace = 0;
  ASSERT_EQ(tjDecompressHeader3(handle, frame.jpeg.data(), frame.jpeg.size(), &w, &h, &subsampling,
                                &colourspace),
            0);
  tjDestroy(handle);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 576);
  const Eigen::Vector2d centre = renderer->Project(camera.target, camera);
  EXPECT_NEAR(centre.x(), 512.0, 1e-6);
  EXPECT_NEAR(centre.y(), 288.0, 1e-6);
  const Eigen::Vector2d elbow = renderer->Project(scene_.link_poses[3].translation(), camera);
  const PickResult pick =
      renderer->Pick(static_cast<int>(std::floor(elbow.x())), static_cast<int>(elbow.y()));
  ASSERT_TRUE(pick.hit);
  EXPECT_EQ(pick.link_index, 3);
  const Eigen::Vector2d tip =
      renderer->Project(scene_.tool_pose * Eigen::Vector3d(0, 0, -0.01), camera);
  EXPECT_EQ(renderer->Pick(static_cast<int>(tip.x()), static_cast<int>(tip.y())).link_index, 6);
  EXPECT_FALSE(renderer->Pick(1023, 575).hit || renderer->Pick(1024, 10).hit);
  // Out-of-range sizes are clamped.
  renderer->Resize(10, 5000);
  EXPECT_EQ(renderer->width(), kMinPictureWidth);
  EXPECT_EQ(renderer->height(), kMaxPictureHeight);
  renderer->Draw(scene_, camera);
  EXPECT_EQ(renderer->EncodeJpeg().width, kMinPictureWidth);
}

// The desired pose's ghost is seen but never picked: picks through it give what lies behind, as
// in a picture without it.
TEST_F(RendererTest, GhostIsDrawnButNotPickable) {
  const Camera camera = FrontLeft();
  const Eigen::Isometry3d desired =
      Eigen::Translation3d(scene_.tool_pose.translation() + Eigen::Vector3d(0, -0.25, 0)) *
      Eigen::Quaterniond(scene_.tool_pose.linear());
  scene_.ghost = desired;
  Scene no_ghost = scene_;
  no_ghost.ghost.reset();
  int seen = 0;
  for (const double along : {-0.02, -0.04, -0.06, -0.08}) {  // inside the ghost's stick
    const Eigen::Vector3d point = desired * Eigen::Vector3d(0, 0, along);
    std::vector<unsigned char> with, without;
    renderer_->Draw(no_ghost, camera);
    renderer_->ReadRgb(without);
    const auto [x, y] = PixelOf(point, camera);
    const PickResult behind = renderer_->Pick(x, y);
    renderer_->Draw(scene_, camera);
    renderer_->ReadRgb(with);
    const PickResult pick = renderer_->Pick(x, y);
    EXPECT_EQ(pick.hit, behind.hit);
    EXPECT_EQ(pick.link_index, behind.link_index);
    EXPECT_NE(pick.link_index, 6);
    EXPECT_LT((pick.point_world - behind.point_world).norm(), 1e-9);
    const auto a = Rgb(with, x, y), b = Rgb(without, x, y);
    seen += std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 30;
  }
  EXPECT_GE(seen, 3);
  std::vector<unsigned char> rgb;
  renderer_->ReadRgb(rgb);
  WritePng(kOutputDir + "/ghost.png", rgb, 640, 480);
}

// Under teleoperation the target gizmo is drawn at the target: its arrows pick as the move handles
// along world x, y, z and its rings as the turn handles; without teleoperation nothing is there.
TEST_F(RendererTest, TheTargetGizmoIsDrawnAndItsHandlesPick) {
  Camera camera = FrontLeft();
  const Eigen::Vector3d target = scene_.tool_pose.translation() + Eigen::Vector3d(0, -0.2, 0.1);
  scene_.ghost = Eigen::Translation3d(target) * Eigen::Quaterniond(scene_.tool_pose.linear());
  scene_.gizmo = target;
  renderer_->Draw(scene_, camera);
  int found = 0;
  for (int k = 0; k < 3; ++k) {
    // The arrow's shaft (0.035 m to 0.105 m from the centre), inside the rings' 0.075 m.
    const auto [x, y] = PixelOf(target + 0.05 * Eigen::Vector3d::Unit(k), camera);
    const PickResult pick = renderer_->Pick(x, y);
    EXPECT_EQ(pick.gizmo, k) << "move handle " << k << " at " << x << "," << y;
    found += pick.gizmo == k;
    // A ring point: 0.075 m from the centre in the plane normal to axis k, away from the other
    // rings (which cross this one on the axes).
    const Eigen::Vector3d on_ring =
        target + 0.075 * std::sqrt(0.5) *
                     (Eigen::Vector3d::Unit((k + 1) % 3) + Eigen::Vector3d::Unit((k + 2) % 3));
    const auto [rx, ry] = PixelOf(on_ring, camera);
    int ring = -1;  // the ring is 8 mm thick: look one pixel around the projection too
    for (int dx = -1; dx <= 1 && ring < 0; ++dx) {
      for (int dy = -1; dy <= 1 && ring < 0; ++dy) {
        const PickResult r = renderer_->Pick(rx + dx, ry + dy);
        if (r.gizmo >= 3) ring = r.gizmo;
      }
    }
    EXPECT_EQ(ring, 3 + k) << "turn handle " << k;
  }
  std::vector<unsigned char> rgb;
  renderer_->ReadRgb(rgb);
  WritePng(kOutputDir + "/gizmo.png", rgb, 640, 480);
  scene_.gizmo.reset();
  renderer_->Draw(scene_, camera);
  const auto [x, y] = PixelOf(target + 0.05 * Eigen::Vector3d::UnitX(), camera);
  EXPECT_EQ(renderer_->Pick(x, y).gizmo, -1);
  EXPECT_EQ(found, 3);
}

// The test robot whose tool is a block of 0.04 x 0.04 x 0.12 m given as a package:// mesh
// (tests/assets/package_robot): the renderer finds the mesh and draws it, wider than the shipped
// arm's stick of 0.03 m: in a window around the tool, more pixels pick the tool (link 6).
TEST_F(RendererTest, APackageMeshVisualIsFoundAndDrawn) {
  RenderOptions options = Lwr4Options();
  options.robot =
      std::make_shared<const control::RobotDescription>(control::RobotDescription::FromUrdfFile(
          std::string(HRISIM_TESTS_DIR) + "/assets/package_robot/urdf/lwr4_block_tool.urdf"));
  auto block = MakeRenderer(options);  // a mesh the renderer did not find would fail here
  ASSERT_TRUE(block);
  const Camera camera = FrontLeft();
  block->Draw(scene_, camera);
  renderer_->Draw(scene_, camera);
  Eigen::AlignedBox2d window;
  for (const double z : {0.0, 0.12}) {
    window.extend(renderer_->Project(scene_.link_poses[6] * Eigen::Vector3d(0, 0, z), camera));
  }
  int block_pixels = 0, stick_pixels = 0;
  for (int y = static_cast<int>(window.min().y()) - 15; y <= window.max().y() + 15; ++y) {
    for (int x = static_cast<int>(window.min().x()) - 15; x <= window.max().x() + 15; ++x) {
      block_pixels += block->Pick(x, y).link_index == 6;
      stick_pixels += renderer_->Pick(x, y).link_index == 6;
    }
  }
  std::cout << "tool pixels: block " << block_pixels << ", stick " << stick_pixels << "\n";
  EXPECT_GT(stick_pixels, 50);
  EXPECT_GT(block_pixels, 1.2 * stick_pixels);
}

TEST_F(RendererTest, ProjectMatchesTheCameraGeometry) {
  const Camera camera;
  const Eigen::Vector2d centre = renderer_->Project(camera.target, camera);
  EXPECT_NEAR(centre.x(), 320.0, 1e-6);
  EXPECT_NEAR(centre.y(), 240.0, 1e-6);
  // A point above the target appears above the centre (y grows downwards).
  EXPECT_LT(renderer_->Project(camera.target + Eigen::Vector3d(0, 0, 0.1), camera).y(), 240.0);
}

}  // namespace
}  // namespace hrisim::render
