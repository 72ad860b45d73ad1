// The C++ half of tests/reference/check_unet_parity.py: loads a PyTorch ConditionalUnet1D's state
// dict (tensors "unet.*") into ours by the original's names, runs the stored inputs and compares
// with PyTorch's output. Exit 0 when within 1e-4 relative, 1 otherwise.
// Usage: unet_parity FIXTURE.safetensors DOWN_DIMS STEP_EMBED_DIM GLOBAL_COND_DIM
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/io/safetensors.h"
#include "core/random/rng.h"
#include "learners/diffusion/unet1d.h"
#include "tests/reference/parity.h"

int main(int argc, char** argv) {
  using namespace g2p;
  if (argc != 5) {
    std::cerr << "usage: unet_parity FIXTURE DOWN_DIMS STEP_EMBED_DIM GLOBAL_COND_DIM\n";
    return 2;
  }
  try {
    const SafetensorsFile f = LoadSafetensors(argv[1]);
    diffusion::UnetShape shape;
    shape.down_dims.clear();
    std::istringstream dims(argv[2]);
    for (std::string d; std::getline(dims, d, ',');) shape.down_dims.push_back(std::stoll(d));
    shape.step_embed_dim = std::stoll(argv[3]);
    shape.global_cond_dim = std::stoll(argv[4]);
    Rng rng(0);
    diffusion::ConditionalUnet1D unet(shape, rng);
    std::map<std::string, Tensor> weights;
    for (const auto& [name, t] : f.tensors)
      if (name.rfind("unet.", 0) == 0) weights[name.substr(5)] = t;
    unet.LoadState(weights, argv[1]);  // every parameter by name, shapes equal
    if (weights.size() != unet.NamedParameters().size()) {
      std::cerr << "PyTorch has " << weights.size() << " tensors, ours " << unet.NamedParameters().size() << "\n";
      return 1;
    }
    std::vector<int64_t> t;
    const Tensor& ts = f.tensors.at("input.timesteps");
    for (int64_t i = 0; i < ts.numel(); ++i) t.push_back(static_cast<int64_t>(ts.data()[i]));
    NoGradGuard no_grad;
    const Tensor out = unet(Var(f.tensors.at("input.sample")), t, Var(f.tensors.at("input.global_cond"))).value().Contiguous();
    return testing::CompareWithPytorch(out, f.tensors.at("expected"), "UNet output", weights.size());
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
