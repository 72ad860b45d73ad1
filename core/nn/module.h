// Module: a tree of named parameters, buffers and submodules, with PyTorch's state-dict naming
// ("contact.conv1.weight"), so checkpoints load in a PyTorch re-implementation unchanged.
// Buffers (torch's register_buffer) are state that is saved but not trained: normaliser
// statistics, EMA weights.
//
// Modules own their submodules as members and register them by pointer in the constructor, so
// a Module is neither copyable nor movable (hold one in a unique_ptr to move it).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/autodiff/var.h"

namespace g2p {

class Rng;

class Module {
 public:
  Module() = default;
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  // Parameters in registration order, depth first, with dotted names.
  std::vector<std::pair<std::string, Var>> NamedParameters() const;
  std::vector<Var> Parameters() const;
  int64_t NumParameters() const;

  void Train(bool on);  // recursively: dropout active or not
  bool training() const { return training_; }
  void ZeroGrad();

  // Buffers in registration order, depth first, with dotted names (views of the module's own).
  std::vector<std::pair<std::string, Tensor>> NamedBuffers() const;

  // Copies tensors by name into the parameters and buffers; every one must be present, shapes
  // equal. `source` names the origin (a file) in error messages.
  void LoadState(const std::map<std::string, Tensor>& state, const std::string& source);
  std::map<std::string, Tensor> State() const;  // parameters and buffers

 protected:
  Var& RegisterParameter(const std::string& name, Tensor init);
  // Returns a handle on the buffer's storage (tensors share storage): keep it as a member and
  // write into it (normaliser fits, EMA updates); loading copies into the same storage.
  Tensor RegisterBuffer(const std::string& name, Tensor init);
  // A child registered under "" shares its parent's names (a wrapper that is not a level of the
  // state dict, as a PyTorch module whose layers are attributes of its parent).
  void RegisterModule(const std::string& name, Module* child);

 private:
  void Collect(const std::string& prefix, std::vector<std::pair<std::string, Var>>& out) const;
  void CollectBuffers(const std::string& prefix, std::vector<std::pair<std::string, Tensor>>& out) const;
  std::vector<std::pair<std::string, Var>> params_;
  std::vector<std::pair<std::string, Tensor>> buffers_;
  std::vector<std::pair<std::string, Module*>> children_;
  bool training_ = true;
};

// A parameterless node that only groups children under a name (torch.nn.Sequential's role in
// a state dict, where layers without parameters leave gaps in the indices).
class Container final : public Module {
 public:
  void Adopt(const std::string& name, Module* child) { RegisterModule(name, child); }
};

// PyTorch's default initialisers.
// kaiming_uniform_(a=√5) as Linear/Conv use it: U(−1/√fan_in, 1/√fan_in).
Tensor KaimingUniformDefault(const Shape& shape, int64_t fan_in, Rng& rng);
Tensor XavierUniform(const Shape& shape, int64_t fan_in, int64_t fan_out, Rng& rng);

}  // namespace g2p
