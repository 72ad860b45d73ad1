// Rendered training batches for the learned backbone (scene_batches.h).
#include "experiments/backbone/scene_batches.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <filesystem>

#include "core/random/rng.h"
#include "experiments/media/files.h"
#include "learners/backbone/scene_targets.h"
#include "sim_bullet/scenes/random_scene.h"

namespace g2p::backbone {
namespace {

constexpr uint64_t kAugmentStream = uint64_t{1} << 40;  // past any scene index

// The random-scene seed of stream `stream` (0 training, 1 validation) of a run seeded `seed`.
uint64_t StreamSeed(uint64_t seed, uint64_t stream) {
  return 2 * seed + stream;
}

void WriteImage(const render::Frame& f, bool augment, Rng& rng, float* out) {
  constexpr int64_t plane = kTargetSize * kTargetSize;
  const float brightness = augment ? static_cast<float>(rng.Uniform(-0.1, 0.1)) : 0.0f;
  const float contrast = augment ? static_cast<float>(rng.Uniform(0.75, 1.25)) : 1.0f;
  float gain[3] = {1, 1, 1};
  if (augment)
    for (float& g : gain) g = static_cast<float>(rng.Uniform(0.92, 1.08));
  const float noise = augment ? static_cast<float>(rng.Uniform(0.0, 0.03)) : 0.0f;
  for (int64_t i = 0; i < plane; ++i)
    for (int c = 0; c < 3; ++c) {
      float v = f.rgb[static_cast<size_t>(i) * 3 + c] / 255.0f;
      if (augment)
        v = (v - 0.5f) * contrast + 0.5f + brightness + (v * (gain[c] - 1.0f)) +
            noise * static_cast<float>(rng.Normal());
      out[c * plane + i] = std::clamp(v, 0.0f, 1.0f);
    }
}

}  // namespace

int SceneClassCount() {
  return scenes::NumSceneClasses();
}
int FirstObjectSceneClass() {
  return scenes::kFirstObject;
}

BatchSource SceneBatches(uint64_t seed) {
  return [seed](uint64_t stream, int64_t first, int64_t n, bool augment) {
    const int classes = scenes::NumSceneClasses();
    const int64_t q = TargetQuantities(classes), per_target = q * kSubCells * kFeatureGrid * kFeatureGrid;
    SceneBatch b{Tensor::Empty({n, 3, kTargetSize, kTargetSize}),
                 Tensor::Empty({n, q, kSubCells, kFeatureGrid, kFeatureGrid})};
    render::Rasterizer raster;
    render::Frame frame;
    for (int64_t i = 0; i < n; ++i) {
      const uint64_t index = static_cast<uint64_t>(first + i);
      scenes::RenderRandomScene(scenes::SampleRandomScene(StreamSeed(seed, stream), index, kTargetSize), raster, frame);
      Rng rng(StreamSeed(seed, stream), kAugmentStream + index);
      WriteImage(frame, augment, rng, b.images.data() + i * 3 * kTargetSize * kTargetSize);
      SceneTargets(frame.mask.data(), frame.depth.data(), classes, b.targets.data() + i * per_target);
    }
    return b;
  };
}

int WriteScenePictures(uint64_t seed, int n, const std::string& dir) {
  std::filesystem::create_directories(dir);
  render::Rasterizer raster;
  render::Frame f;
  for (int i = 0; i < n; ++i) {
    scenes::RenderRandomScene(scenes::SampleRandomScene(StreamSeed(seed, 0), static_cast<uint64_t>(i), kTargetSize),
                              raster, f);
    cv::Mat out(f.height, 2 * f.width, CV_8UC3);
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const uint8_t* p = &f.rgb[(static_cast<size_t>(y) * f.width + x) * 3];
        out.at<cv::Vec3b>(y, x) = cv::Vec3b(p[2], p[1], p[0]);
        Rng colour(static_cast<uint64_t>(f.mask[static_cast<size_t>(y) * f.width + x]), 3);  // a colour per class
        out.at<cv::Vec3b>(y, f.width + x) =
            cv::Vec3b(static_cast<uint8_t>(colour.Integer(30, 256)), static_cast<uint8_t>(colour.Integer(30, 256)),
                      static_cast<uint8_t>(colour.Integer(30, 256)));
      }
    media::WriteImage(dir + "/scene_" + std::to_string(i) + ".png", out);
  }
  return n;
}

}  // namespace g2p::backbone
