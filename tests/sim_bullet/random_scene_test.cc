// Random scenes of the asset library (the learned backbone's training images): determinism,
// classes in range and named, objects in view, and variety across the stream.
#include <gtest/gtest.h>

#include <set>

#include "sim_bullet/kitchen/objects.h"
#include "sim_bullet/scenes/random_scene.h"

namespace g2p::scenes {
namespace {

render::Frame Render(uint64_t seed, uint64_t index) {
  render::Rasterizer raster;
  render::Frame f;
  RenderRandomScene(SampleRandomScene(seed, index), raster, f);
  return f;
}

TEST(RandomScene, TheSameSeedAndIndexGiveTheSameImage) {
  const render::Frame a = Render(4, 17), b = Render(4, 17), c = Render(4, 18);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_NE(a.rgb, c.rgb);
}

TEST(RandomScene, MasksHoldNamedClassesAndObjectsAreUsuallyInView) {
  EXPECT_EQ(NumSceneClasses(), kFirstObject + static_cast<int>(kitchen::Catalog().size()));
  EXPECT_EQ(SceneClassName(kSky), "sky");
  EXPECT_EQ(SceneClassName(kFirstObject), kitchen::Catalog()[0].name);
  int with_objects = 0;
  std::set<int32_t> seen;
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    const render::Frame f = Render(0, static_cast<uint64_t>(i));
    ASSERT_EQ(f.width, 128);
    bool object = false;
    for (size_t p = 0; p < f.mask.size(); ++p) {
      const int32_t c = f.mask[p];
      ASSERT_TRUE(c >= 0 && c < NumSceneClasses()) << c;
      seen.insert(c);
      object |= c >= kFirstObject;
      ASSERT_EQ(f.depth[p] > 0, c != kSky) << "depth and mask disagree at " << p;
    }
    with_objects += object;
  }
  EXPECT_GE(with_objects, n * 8 / 10);
  // Across 40 scenes most of the catalogue appears, and every fixture class.
  int kinds = 0;
  for (int32_t c : seen) kinds += c >= kFirstObject;
  EXPECT_GE(kinds, 12) << "object kinds seen";
  for (int32_t c : {kFloor, kSurface}) EXPECT_TRUE(seen.count(c)) << SceneClassName(c);
}

}  // namespace
}  // namespace g2p::scenes
