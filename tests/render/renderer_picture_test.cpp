// The renderer's picture: the elbow's shadow on the table where the default camera sees it, the
// smoothing of the arm's silhouette (multisampling and the FXAA pass), the default picture against
// the four-sample one, and the static cache against drawing everything.
#include "renderer_fixture.h"

namespace hrisim::render {
namespace {

using namespace render_test;  // NOLINT: the oracle, the fixture and the picture helpers

TEST_F(RendererTest, ElbowShadowFallsOnTheTableWhereTheDefaultCameraSeesIt) {
  RenderOptions shadowed = Plain();
  RenderOptions unshadowed = Plain();
  unshadowed.shadows = false;
  auto with = MakeRenderer(shadowed), without = MakeRenderer(unshadowed);
  ASSERT_TRUE(with && without);
  const Eigen::Vector3d light = shadowed.light_direction.normalized();
  const Camera camera;
  for (const std::string name : {"case1", "ideal_tracking"}) {
    SCOPED_TRACE(name);
    auto scenario = std::make_shared<hri::Scenario>(
        hri::LoadScenarioFile(kAssets + "/scenarios/" + name + ".yaml"));
    ASSERT_TRUE(scenario->scene.table);
    control::ModelData data;
    control::ForwardKinematics(*model_, data, scenario->robot.initial_q);
    Scene snapshot;  // what scene_adapter makes of the scenario at its start
    snapshot.link_poses = data.link_pose_world;
    snapshot.tool_pose = data.tip_pose_world;
    snapshot.statics = scene_adapter::MakeStaticScene(scenario->scene);

    const Eigen::Vector3d elbow = data.link_pose_world[3].translation();
    ASSERT_GT(elbow.z(), 0.2);
    const Eigen::Vector3d shadow = elbow - (elbow.z() / light.z()) * light;
    std::cout << name << " elbow " << elbow.transpose() << " shadow " << shadow.transpose()
              << " px " << with->Project(shadow, camera).transpose() << "\n";
    // A table point whose path towards the light passes no link and no obstacle.
    std::vector<Eigen::Vector3d> chain = {Eigen::Vector3d::Zero()};
    for (const Eigen::Isometry3d& pose : data.link_pose_world) chain.push_back(pose.translation());
    chain.push_back(data.tip_pose_world.translation());
    std::optional<Eigen::Vector3d> bright;
    for (const Eigen::Vector3d& candidate :
         {Eigen::Vector3d(0.8, -0.5, 0), Eigen::Vector3d(0.2, -0.55, 0),
          Eigen::Vector3d(0.9, 0.2, 0), Eigen::Vector3d(-0.2, 0.4, 0)}) {
      const Eigen::Vector2d pixel = with->Project(candidate, camera);
      bool clear = pixel.x() > 10 && pixel.x() < 630 && pixel.y() > 10 && pixel.y() < 470;
      for (size_t k = 0; k + 1 < chain.size(); ++k) {
        clear = clear && RayToSegment(candidate, light, chain[k], chain[k + 1]) > 0.25;
      }
      for (const physics::ObstacleDesc& o : scenario->scene.obstacles) {
        clear = clear && RayToSegment(candidate, light, o.position, o.position) > 0.25;
      }
      if (clear) {
        bright = candidate;
        break;
      }
    }
    ASSERT_TRUE(bright.has_value());

    std::vector<unsigned char> rgb_with, rgb_without;
    with->Draw(snapshot, camera);
    with->ReadRgb(rgb_with);
    without->Draw(snapshot, camera);
    without->ReadRgb(rgb_without);
    WritePng(kOutputDir + "/shadow_" + name + ".png", rgb_with, 640, 480);
    const auto [sx, sy] = PixelOf(shadow, camera);
    const auto [bx, by] = PixelOf(*bright, camera);
    for (const auto& [x, y] : {std::pair{sx, sy}, std::pair{bx, by}}) {
      const PickResult pick = with->Pick(x, y);  // the table, not an arm in front of it
      ASSERT_TRUE(pick.hit) << x << "," << y;
      EXPECT_EQ(pick.link_index, -2);
      EXPECT_NEAR(pick.point_world.z(), 0.0, 0.01);
    }
    const double dark_on = Brightness(rgb_with, 640, sx, sy);
    const double bright_on = Brightness(rgb_with, 640, bx, by);
    const double dark_off = Brightness(rgb_without, 640, sx, sy);
    const double bright_off = Brightness(rgb_without, 640, bx, by);
    EXPECT_LT(dark_on, bright_on - 30) << "shadow pixel " << sx << "," << sy;
    EXPECT_NEAR(dark_off, bright_off, 8.0);
    EXPECT_NEAR(bright_on, bright_off, 8.0);  // the lit table is the same either way
  }
}

// Fraction of the arm's silhouette crossings (rows and columns, both ways, background to at least
// four arm pixels) whose first two arm pixels include one of intermediate colour: between the
// background and the arm colour four pixels in, 15..85 % of the way.

TEST_F(RendererTest, MultisamplingSmoothsTheArmsSilhouette) {
  RenderOptions aliased = Plain(), smoothed = Plain();
  aliased.samples = 1;
  aliased.fxaa = false;
  smoothed.samples = 4;
  aliased.shadows = smoothed.shadows = false;
  auto one = MakeRenderer(aliased), four = MakeRenderer(smoothed);
  ASSERT_TRUE(one && four);
  EXPECT_EQ(one->samples(), 1);
  EXPECT_GT(four->samples(), 1);
  scene_.statics = std::make_shared<StaticScene>();  // the arm against the background only
  std::vector<unsigned char> rgb_one, rgb_four;
  one->Draw(scene_, FrontLeft());
  one->ReadRgb(rgb_one);
  four->Draw(scene_, FrontLeft());
  four->ReadRgb(rgb_four);
  WritePng(kOutputDir + "/edges_1x.png", rgb_one, 640, 480);
  WritePng(kOutputDir + "/edges_4x.png", rgb_four, 640, 480);
  const double f1 = MixedEdgeFraction(rgb_one, 640, 480);
  const double f4 = MixedEdgeFraction(rgb_four, 640, 480);
  std::cout << "silhouette crossings with intermediate colour: 1 sample " << f1 << ", "
            << four->samples() << " samples " << f4 << "\n";
  EXPECT_GT(f4, 0.5);
  EXPECT_GT(f4, f1 + 0.3);
  // Picking reads one sample per pixel: the elbow is still link_4.
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), FrontLeft());
  EXPECT_EQ(four->Pick(x, y).link_index, 3);
  EXPECT_EQ(one->Pick(x, y).link_index, 3);
}

// The FXAA pass (the default with 1 sample) blends the silhouette's edge pixels as 4 samples do,
// and picking still reads the unsmoothed IDs.
TEST_F(RendererTest, TheFxaaPassSmoothsTheArmsSilhouette) {
  RenderOptions aliased = Plain(), smoothed = Plain();
  aliased.fxaa = false;
  ASSERT_EQ(smoothed.samples, 1);
  ASSERT_TRUE(smoothed.fxaa);
  aliased.shadows = smoothed.shadows = false;
  auto one = MakeRenderer(aliased), fxaa = MakeRenderer(smoothed);
  ASSERT_TRUE(one && fxaa);
  scene_.statics = std::make_shared<StaticScene>();  // the arm against the background only
  std::vector<unsigned char> rgb_one, rgb_fxaa;
  one->Draw(scene_, FrontLeft());
  one->ReadRgb(rgb_one);
  fxaa->Draw(scene_, FrontLeft());
  fxaa->ReadRgb(rgb_fxaa);
  WritePng(kOutputDir + "/edges_fxaa.png", rgb_fxaa, 640, 480);
  const double f1 = MixedEdgeFraction(rgb_one, 640, 480);
  const double fx = MixedEdgeFraction(rgb_fxaa, 640, 480);
  std::cout << "silhouette crossings with intermediate colour: 1 sample " << f1 << ", FXAA " << fx
            << "\n";
  EXPECT_GT(fx, 0.5);
  EXPECT_GT(fx, f1 + 0.3);
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), FrontLeft());
  EXPECT_EQ(fxaa->Pick(x, y).link_index, 3);
}

// The default picture (1 sample, FXAA, planar shadows, the static part cached) against the 4-sample
// picture with the shadow map, case 1 at 1280 x 720: they differ little on average (same lighting;
// edges and the arm's shading of itself differ), the elbow's shadow is as dark on the table in
// both, and a picture drawn from the cache is one drawn without it but for a few edge pixels.
TEST_F(RendererTest, TheDefaultPictureMatchesTheFourSamplePicture) {
  RenderOptions multisampled = Lwr4Options(), cheap = Lwr4Options(), uncached = Lwr4Options();
  for (RenderOptions* o : {&multisampled, &cheap, &uncached}) {
    o->width = 1280;
    o->height = 720;
  }
  multisampled.samples = 4;
  multisampled.shadow_method = RenderOptions::ShadowMethod::kMap;
  uncached.cache_static = false;
  auto a = MakeRenderer(multisampled), b = MakeRenderer(cheap), c = MakeRenderer(uncached);
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->samples(), 4);
  auto scenario =
      std::make_shared<hri::Scenario>(hri::LoadScenarioFile(kAssets + "/scenarios/case1.yaml"));
  control::ModelData data;
  control::ForwardKinematics(*model_, data, scenario->robot.initial_q);
  Scene scene;
  scene.link_poses = data.link_pose_world;
  scene.tool_pose = data.tip_pose_world;
  scene.ghost = Eigen::Isometry3d(Eigen::Translation3d(0, 0.03, 0)) * data.tip_pose_world;
  scene.statics = scene_adapter::MakeStaticScene(scenario->scene);
  const Camera camera;
  std::vector<unsigned char> rgb_a, rgb_b, rgb_c;
  a->Draw(scene, camera);
  a->ReadRgb(rgb_a);
  b->Draw(scene, camera);  // fills the cache
  b->Draw(scene, camera);  // from the cache
  b->ReadRgb(rgb_b);
  c->Draw(scene, camera);
  c->ReadRgb(rgb_c);
  WritePng(kOutputDir + "/picture_msaa4_map.png", rgb_a, 1280, 720);
  WritePng(kOutputDir + "/picture_fxaa_planar.png", rgb_b, 1280, 720);
  double diff = 0, cache_diff = 0;
  for (size_t i = 0; i < rgb_a.size(); ++i) {
    diff += std::abs(rgb_a[i] - rgb_b[i]);
    cache_diff += std::abs(rgb_b[i] - rgb_c[i]);
  }
  diff /= static_cast<double>(rgb_a.size());
  cache_diff /= static_cast<double>(rgb_a.size());
  const Eigen::Vector3d light = multisampled.light_direction.normalized();
  const Eigen::Vector3d elbow = data.link_pose_world[3].translation();
  const Eigen::Vector2d px = a->Project(elbow - (elbow.z() / light.z()) * light, camera);
  const int sx = static_cast<int>(px.x()), sy = static_cast<int>(px.y());
  const double dark_a = Brightness(rgb_a, 1280, sx, sy), dark_b = Brightness(rgb_b, 1280, sx, sy);
  std::cout << "mean |4 samples + map - default| " << diff << " levels; elbow shadow " << dark_a
            << " vs " << dark_b << "; cached vs drawn: mean " << cache_diff << " levels\n";
  EXPECT_LT(diff, 3.0);  // of 255 a channel; a shifted or missing table, arm or shadow: 10+
  EXPECT_NEAR(dark_a, dark_b, 12.0);
  EXPECT_LT(cache_diff, 0.5);  // the static part smoothed once on its own: a few edge pixels
  // Picking from the cached picture finds the table and the elbow.
  EXPECT_EQ(b->Pick(sx, sy).link_index, -2);
  EXPECT_TRUE(b->Pick(sx, sy).hit);
  const Eigen::Vector2d pe = b->Project(elbow, camera);
  EXPECT_EQ(b->Pick(static_cast<int>(pe.x()), static_cast<int>(pe.y())).link_index, 3);
}

// The static cache under MSAA (a multisampled cache copied into the multisampled target) and after
// a camera change: the same picture as drawing everything each frame, and picks that follow.
TEST_F(RendererTest, TheStaticCacheFollowsTheCameraWithMultisampling) {
  for (const int samples : {1, 4}) {
    SCOPED_TRACE(samples);
    RenderOptions cached = Lwr4Options(), drawn = Lwr4Options();
    cached.samples = drawn.samples = samples;
    drawn.cache_static = false;
    auto a = MakeRenderer(cached), b = MakeRenderer(drawn);
    ASSERT_TRUE(a && b);
    std::vector<unsigned char> rgb_a, rgb_b;
    for (const Camera& camera : {Camera{}, FrontLeft(), FrontLeft(), Camera{}}) {
      a->Draw(scene_, camera);
      a->ReadRgb(rgb_a);
      b->Draw(scene_, camera);
      b->ReadRgb(rgb_b);
      double mean = 0;
      for (size_t i = 0; i < rgb_a.size(); ++i) mean += std::abs(rgb_a[i] - rgb_b[i]);
      mean /= static_cast<double>(rgb_a.size());
      std::cout << samples << " samples: cached against drawn, mean " << mean << " levels\n";
      // The cached static part is smoothed on its own, the rest where the arm may be: a few
      // edge pixels differ. A stale cache (the other camera's table) differs over much of it.
      EXPECT_LT(mean, samples == 1 ? 0.5 : 0.01);
      const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), camera);
      EXPECT_EQ(a->Pick(x, y).link_index, 3);
    }
  }
}

}  // namespace
}  // namespace hrisim::render
