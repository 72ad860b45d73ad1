// The renderer against independent pinhole geometry: projection, depth, occlusion, clipping,
// shading, background replacement; and the mesh primitives' closure and orientation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/util/check.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::render {
namespace {

using Eigen::Vector3f;

Instance At(const Mesh& m, const Vector3f& p, int id, const Vector3f& colour = Vector3f(0.8f, 0.8f, 0.8f)) {
  Instance i;
  i.mesh = &m;
  i.pose = Eigen::Isometry3f(Eigen::Translation3f(p));
  i.id = id;
  i.colour = colour;
  return i;
}

// Camera at the origin looking along world +x, world z up (image up).
Camera ForwardCamera(int size = 128) {
  return MakeCamera(size, size, 60.0f, LookAt(Vector3f::Zero(), Vector3f::UnitX()));
}

TEST(Mesh, PrimitivesAreClosedWithOutwardNormals) {
  const float pi = std::numbers::pi_v<float>;
  const Mesh box = Box({0.1f, 0.2f, 0.3f}), cyl = Cylinder(0.5f, 1.0f, 64), ball = Sphere(1.0f, 24, 48);
  EXPECT_TRUE(box.IsClosed());
  EXPECT_NEAR(box.SignedVolume(), 0.2f * 0.4f * 0.6f, 1e-6);
  EXPECT_TRUE(cyl.IsClosed());
  EXPECT_NEAR(cyl.SignedVolume(), pi * 0.25f * 2.0f, 0.01);
  EXPECT_TRUE(ball.IsClosed());
  EXPECT_NEAR(ball.SignedVolume(), 4.0f / 3.0f * pi, 0.03);
  // A bowl: up the outside, over the rim, down the inside; its solid volume is the wall's.
  const Mesh bowl =
      Lathe({{0.0f, 0.0f}, {0.1f, 0.0f}, {0.1f, 0.05f}, {0.09f, 0.05f}, {0.09f, 0.01f}, {0.0f, 0.01f}}, 64);
  EXPECT_TRUE(bowl.IsClosed());
  EXPECT_NEAR(bowl.SignedVolume(), pi * (0.01f * 0.05f - 0.0081f * 0.04f), 2e-5);
}

TEST(Renderer, ProjectsWhereThePinholeModelSays) {
  const Mesh cube = Box({0.02f, 0.02f, 0.02f});
  const Vector3f p(1.0f, 0.3f, -0.2f);  // ahead, to the left, below
  Rasterizer r;
  Frame f;
  const Camera c = ForwardCamera();
  r.Render({At(cube, p, 7)}, c, Lighting{}, f);
  // Independent projection: camera x = −world y, y = −world z, z = world x.
  const double u = c.K(0, 0) * (-p.y()) / p.x() + c.K(0, 2), v = c.K(1, 1) * (-p.z()) / p.x() + c.K(1, 2);
  double su = 0, sv = 0, n = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      if (f.mask[y * f.width + x] == 7) {
        su += x + 0.5;
        sv += y + 0.5;
        ++n;
      }
  ASSERT_GT(n, 4);
  EXPECT_NEAR(su / n, u, 0.5);
  EXPECT_NEAR(sv / n, v, 0.5);
}

TEST(Renderer, DepthIsCameraZOfTheNearestSurface) {
  const Mesh wall = Box({0.01f, 2.0f, 2.0f});  // a wall facing the camera, front face at x = 1.49
  Rasterizer r;
  Frame f;
  r.Render({At(wall, {1.5f, 0, 0}, 1)}, ForwardCamera(), Lighting{}, f);
  for (float d : f.depth) ASSERT_NEAR(d, 1.49f, 1e-4);  // a fronto-parallel plane: constant z
}

TEST(Renderer, ZBufferNotDrawOrderDecidesOcclusion) {
  const Mesh near_box = Box({0.05f, 0.05f, 0.05f}), far_box = Box({0.2f, 0.2f, 0.2f});
  Rasterizer r;
  Frame a, b;
  const Instance n = At(near_box, {1.0f, 0, 0}, 1), fa = At(far_box, {3.0f, 0, 0}, 2);
  r.Render({n, fa}, ForwardCamera(), Lighting{}, a);
  r.Render({fa, n}, ForwardCamera(), Lighting{}, b);
  EXPECT_EQ(a.mask[64 * 128 + 64], 1);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.rgb, b.rgb);
  // The far box shows around the near one.
  EXPECT_EQ(a.mask[64 * 128 + 64 + 6], 2);
}

TEST(Renderer, ClipsGeometryBehindTheCamera) {
  // A floor under and behind the camera: below the horizon every pixel sees it, at a depth
  // that grows towards the horizon; nothing wraps around from behind.
  const Mesh floor = Box({5.0f, 5.0f, 0.01f});
  Rasterizer r;
  Frame f;
  r.Render({At(floor, {0, 0, -1.0f}, 3)}, ForwardCamera(), Lighting{}, f);
  for (int y = 90; y < 128; ++y)  // rows whose ground hit lies within the 5 m floor
    for (int x = 0; x < 128; ++x) ASSERT_EQ(f.mask[y * 128 + x], 3) << x << "," << y;
  for (int y = 0; y < 64; ++y) ASSERT_EQ(f.mask[y * 128 + 64], kBackgroundId) << y;
  EXPECT_GT(f.depth[90 * 128 + 64], f.depth[120 * 128 + 64]);
  // The ground-plane depth of row y is h·f / (y + 0.5 − cy) for a camera h above the floor top.
  const Camera c = ForwardCamera();
  EXPECT_NEAR(f.depth[100 * 128 + 64], 0.99 * c.K(1, 1) / (100.5 - c.K(1, 2)), 1e-3);
}

TEST(Renderer, LambertShadingFollowsTheLight) {
  const Mesh wall = Box({0.01f, 2.0f, 2.0f});
  Rasterizer r;
  Frame lit, dim, red;
  Lighting l;
  l.direction = Vector3f(-1, 0, 0);  // towards the camera: the wall's front face is lit fully
  r.Render({At(wall, {1.5f, 0, 0}, 1)}, ForwardCamera(), l, lit);
  l.direction = Vector3f(0, 0, 1);  // grazing: ambient only
  r.Render({At(wall, {1.5f, 0, 0}, 1)}, ForwardCamera(), l, dim);
  EXPECT_EQ(lit.rgb[0], static_cast<uint8_t>(std::lround(0.8 * (0.35 + 0.8) * 255)));
  EXPECT_EQ(dim.rgb[0], static_cast<uint8_t>(std::lround(0.8 * 0.35 * 255)));
  l.direction = Vector3f(-1, 0, 0);
  l.colour = Vector3f(1, 0, 0);
  r.Render({At(wall, {1.5f, 0, 0}, 1)}, ForwardCamera(), l, red);
  EXPECT_GT(red.rgb[0], red.rgb[1]);
  EXPECT_EQ(red.rgb[1], dim.rgb[1]);
}

TEST(Renderer, ReplaceBackgroundTouchesOnlyBackgroundPixels) {
  const Mesh cube = Box({0.1f, 0.1f, 0.1f});
  Rasterizer r;
  Frame f;
  r.Render({At(cube, {1.0f, 0, 0}, 4)}, ForwardCamera(64), Lighting{}, f);
  const Frame before = f;
  ReplaceBackground(f, std::vector<uint8_t>(64 * 64 * 3, 200));
  for (size_t p = 0; p < f.mask.size(); ++p) {
    const bool bg = f.mask[p] == kBackgroundId;
    for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(f.rgb[3 * p + ch], bg ? 200 : before.rgb[3 * p + ch]);
  }
  EXPECT_THROW(ReplaceBackground(f, std::vector<uint8_t>(10)), g2p::Error);
}

TEST(Renderer, MaskCentroidsAreThePixelMeansOfEachId) {
  Frame f;
  f.Resize(16, 8);
  std::fill(f.mask.begin(), f.mask.end(), kBackgroundId);
  for (int y = 2; y < 4; ++y)
    for (int x = 4; x < 10; ++x) f.mask[y * 16 + x] = 1;  // 12 pixels, centres x 4.5 … 9.5, y 2.5 … 3.5
  f.mask[7 * 16 + 15] = 1000;                            // a fixture's id: not an object
  const std::vector<float> c = MaskCentroids(f, 3);
  ASSERT_EQ(c.size(), 9u);
  EXPECT_EQ(c[2], 0.0f);  // id 0: not in view
  EXPECT_EQ(c[0], 0.0f);
  EXPECT_FLOAT_EQ(c[3], 7.0f / 16);
  EXPECT_FLOAT_EQ(c[4], 3.0f / 8);
  EXPECT_EQ(c[5], 12.0f);
  EXPECT_EQ(c[8], 0.0f);
}

TEST(Renderer, SeesTheInsideOfABowlFromAbove) {
  // Concave vessels render their inner wall: looking straight down, the centre pixel is the
  // bowl's inner floor (depth to z = 0.01), not its outer bottom.
  const Mesh bowl =
      Lathe({{0.0f, 0.0f}, {0.1f, 0.0f}, {0.1f, 0.05f}, {0.09f, 0.05f}, {0.09f, 0.01f}, {0.0f, 0.01f}}, 48);
  Rasterizer r;
  Frame f;
  const Camera c = MakeCamera(64, 64, 60.0f, LookAt({0, 0, 0.5f}, Vector3f::Zero(), Vector3f::UnitX()));
  r.Render({At(bowl, Vector3f::Zero(), 9)}, c, Lighting{}, f);
  EXPECT_EQ(f.mask[32 * 64 + 32], 9);
  EXPECT_NEAR(f.depth[32 * 64 + 32], 0.49f, 1e-3);
}

}  // namespace
}  // namespace g2p::render
