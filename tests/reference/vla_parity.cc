// The C++ half of tests/reference/check_vla_parity.py: loads the PyTorch transcription's state
// dict (tensors "model.*", renamed to ours) into the SmolVLA-like model, runs the stored prefix
// inputs, noisy chunk and flow times, and compares the velocity with PyTorch's. Exit 0 when
// within 1e-4 relative, 1 otherwise.
// Usage: vla_parity FIXTURE.safetensors CHANNELS IMAGE_TOKENS KEYPOINTS VOCABULARY WIDTH HEADS LAYERS
#include <cmath>
#include <cstdio>
#include <iostream>

#include "core/io/safetensors.h"
#include "core/random/rng.h"
#include "learners/smolvla/vla_model.h"
#include "tests/reference/parity.h"

int main(int argc, char** argv) {
  using namespace g2p;
  if (argc != 9) {
    std::cerr << "usage: vla_parity FIXTURE CHANNELS IMAGE_TOKENS KEYPOINTS VOCABULARY WIDTH HEADS LAYERS\n";
    return 2;
  }
  try {
    const SafetensorsFile f = LoadSafetensors(argv[1]);
    smolvla::VlaShape s;
    s.channels = std::stoll(argv[2]);
    s.image_tokens = std::stoll(argv[3]);
    s.keypoints = std::stoll(argv[4]);
    s.vocabulary = std::stoll(argv[5]);
    s.width = std::stoll(argv[6]);
    s.heads = std::stoll(argv[7]);
    s.layers = std::stoll(argv[8]);
    const Tensor& x_t = f.tensors.at("input.x_t");
    s.chunk = x_t.size(1);
    s.action_dim = x_t.size(2);
    s.state_dim = f.tensors.at("input.state").size(1);
    Rng rng(0);
    smolvla::VlaModel model(s, rng);
    std::map<std::string, Tensor> weights;
    for (const auto& [name, t] : f.tensors)
      if (name.rfind("model.", 0) == 0) weights[name.substr(6)] = t;
    model.LoadState(weights, argv[1]);
    if (weights.size() != model.NamedParameters().size()) {
      std::cerr << "PyTorch has " << weights.size() << " tensors, ours " << model.NamedParameters().size() << "\n";
      return 1;
    }
    smolvla::VlaBatch b;
    b.tokens = f.tensors.at("input.tokens");
    b.policy_features = f.tensors.at("input.policy");
    b.wrist_features = f.tensors.at("input.wrist");
    b.state = f.tensors.at("input.state");
    const Tensor& words = f.tensors.at("input.words");
    b.words.assign(words.size(0), {});
    for (int64_t i = 0; i < words.numel(); ++i) b.words[i / words.size(1)].push_back(static_cast<int64_t>(words.data()[i]));
    std::vector<double> t;
    for (float v : f.tensors.at("input.t").ToVector()) t.push_back(v);
    NoGradGuard no_grad;
    const Tensor out = model.Velocity(model.Prefix(b), Var(x_t), t).value().Contiguous();
    return testing::CompareWithPytorch(out, f.tensors.at("expected"), "SmolVLA velocity", weights.size());
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
