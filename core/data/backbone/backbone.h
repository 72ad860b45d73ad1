// The frozen image backbone: an RGB image → a feature map [C, 16, 16]. The affordance heads are
// trained on its output and never change it.
//   embedded (the default, embedded.cc): deterministic hand-designed features that ship with the
//     project, no weights; what it is and is not is in docs/affordance.md.
//   learned (scene_cnn.h): the project's own CNN, trained on rendered random scenes; `learned`
//     loads the shipped weights, `learned:FILE` others.
//   onnx (onnx.cc, experiments): any ONNX model through OpenCV's dnn module.
//   npy: features computed elsewhere, read from .npy (the feature cache reads those directly).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "core/tensor/tensor.h"
#include "core/util/registry.h"

namespace g2p {

inline constexpr int kFeatureGrid = 16;

class Backbone {
 public:
  virtual ~Backbone() = default;
  virtual std::string name() const = 0;
  virtual int64_t channels() const = 0;
  // rgb: height × width × 3 bytes, row-major. Returns [C, 16, 16]. Thread-safe.
  virtual Tensor Features(const uint8_t* rgb, int width, int height) const = 0;

  // What the features are computed from. A backbone that sees images (every kind but npy) gives
  // Features; one of features computed elsewhere gives rows instead, [C·16·16] values each in the
  // order the feature cache selects frames (docs/affordance.md), and Features fails.
  enum class Input { kImages, kRows };
  virtual Input input() const { return Input::kImages; }
  virtual int64_t rows() const { return 0; }
  virtual const float* Row(int64_t i) const;  // input() == kRows only
};

// Multi-scale colour statistics, oriented-gradient histograms and a small fixed filter bank per
// 8×8-pixel patch of the image resampled to 128×128, plus the patch's position.
std::unique_ptr<Backbone> MakeEmbeddedBackbone();
inline constexpr int64_t kEmbeddedChannels = 40;

// `npy`: features computed elsewhere, [N, C, 16, 16] in one .npy file, one row per frame in the
// order the feature cache selects frames (docs/affordance.md). It maps rows, not images: Features() throws.
class PrecomputedBackbone final : public Backbone {
 public:
  explicit PrecomputedBackbone(const std::string& path);
  std::string name() const override { return "npy:" + path_; }
  int64_t channels() const override { return features_.size(1); }
  Tensor Features(const uint8_t*, int, int) const override;
  Input input() const override { return Input::kRows; }
  int64_t rows() const override { return features_.size(0); }
  const float* Row(int64_t i) const override;

 private:
  std::string path_;
  Tensor features_;
};

// Backbones by spec, "KIND" or "KIND:ARGUMENT": embedded, learned[:WEIGHTS], npy:FEATURES.npy, and onnx:MODEL.onnx
// (registered by experiments/, which links OpenCV). `options` carries a kind's settings by key
// (onnx: size, mean, std, layout); a kind refuses keys it does not know.
using BackboneOptions = std::map<std::string, std::string>;
using BackboneFactory = std::function<std::unique_ptr<Backbone>(const std::string& argument, const BackboneOptions&)>;
Registry<BackboneFactory>& Backbones();
std::unique_ptr<Backbone> MakeBackbone(const std::string& spec, const BackboneOptions& options = {});

struct BackboneRegistrar {
  BackboneRegistrar(const std::string& kind, BackboneFactory factory) { Backbones().Add(kind, std::move(factory)); }
};

}  // namespace g2p
