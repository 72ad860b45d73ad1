// Optimisers with parameter groups (each with its own learning rate and weight decay), as
// joint fine-tuning needs a lower rate on pre-trained heads than on the policy.
//
// Update rules follow torch.optim exactly: SGD (momentum, dampening 0), Adam (L2 weight decay
// added to the gradient), AdamW (decoupled decay p ← p − lr·wd·p before the Adam step).
// Parameters whose grad is undefined are skipped, as PyTorch skips p.grad is None.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/autodiff/var.h"

namespace g2p {

struct ParamGroup {
  std::string name;
  std::vector<Var> params;
  double lr = 1e-3;
  double weight_decay = 0.0;
};

class Optimizer {
 public:
  explicit Optimizer(std::vector<ParamGroup> groups);
  virtual ~Optimizer() = default;

  virtual void Step() = 0;
  void ZeroGrad();
  // The optimiser's state (moments, momentum buffers, step counts) as named tensors, so a
  // checkpoint resumes training exactly; Load refuses tensors whose shapes do not match.
  virtual std::map<std::string, Tensor> StateTensors() const = 0;
  virtual void LoadStateTensors(const std::map<std::string, Tensor>& tensors, const std::string& source) = 0;
  // Scales every group's base learning rate (what a schedule sets each step).
  void SetLrFactor(double factor) { lr_factor_ = factor; }
  double lr(int group) const { return groups_[group].lr * lr_factor_; }
  const std::vector<ParamGroup>& groups() const { return groups_; }

 protected:
  std::vector<ParamGroup> groups_;
  double lr_factor_ = 1.0;
};

class Sgd final : public Optimizer {
 public:
  Sgd(std::vector<ParamGroup> groups, double momentum = 0.0);
  void Step() override;
  std::map<std::string, Tensor> StateTensors() const override;  // "sgd.<group>.<index>.momentum"
  void LoadStateTensors(const std::map<std::string, Tensor>& tensors, const std::string& source) override;

 private:
  double momentum_;
  std::vector<std::vector<Tensor>> buffers_;  // [group][param], momentum buffers
};

struct AdamOptions {
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  bool decoupled_weight_decay = false;  // true: AdamW
};

class Adam : public Optimizer {
 public:
  Adam(std::vector<ParamGroup> groups, AdamOptions options = {});
  void Step() override;
  std::map<std::string, Tensor> StateTensors() const override;  // "adam.<group>.<index>.m|v|step"
  void LoadStateTensors(const std::map<std::string, Tensor>& tensors, const std::string& source) override;

 private:
  struct State {
    Tensor m, v;
    int64_t step = 0;
  };
  AdamOptions o_;
  std::vector<std::vector<State>> state_;
};

// AdamW: Adam with decoupled weight decay (PyTorch's default weight_decay for AdamW is 1e-2;
// set it per group).
class AdamW final : public Adam {
 public:
  AdamW(std::vector<ParamGroup> groups, AdamOptions options = {}) : Adam(std::move(groups), Decoupled(options)) {}

 private:
  static AdamOptions Decoupled(AdamOptions o) {
    o.decoupled_weight_decay = true;
    return o;
  }
};

// Rescales all gradients so their joint L2 norm is at most max_norm (torch's
// clip_grad_norm_: factor max_norm / (norm + 1e-6)); returns the norm before clipping.
double ClipGradNorm(std::vector<Var> params, double max_norm);  // Vars are handles: grads change in place

// A non-finite loss term or gradient would poison every weight through Adam's moments (and
// clipping does not catch NaN): throws "WHAT step N: loss term 'NAME' is V (HINT)" for the first
// non-finite term, or "WHAT step N: the gradient norm is V (non-finite gradient)". step counts from 0.
void CheckFiniteStep(const std::string& what, int64_t step, const std::vector<std::pair<std::string, Var>>& terms,
                     double grad_norm, const std::string& hint);

// Learning-rate factors per step.
struct Schedule {
  enum class Kind { kConstant, kWarmupCosine } kind = Kind::kConstant;
  int64_t warmup_steps = 0, total_steps = 1;
  // diffusers' get_cosine_schedule_with_warmup: linear warm-up from 0, then half a cosine to 0.
  double Factor(int64_t step) const;
};

// Exponential moving average of weights with diffusion_policy's EMAModel decay:
// decay = 1 − (1 + s/inv_gamma)^(−power), s = max(0, t − update_after_step − 1), 0 while s ≤ 0,
// clamped to [min_value, max_value]; ema ← decay·ema + (1 − decay)·param.
class Ema {
 public:
  struct Options {
    int64_t update_after_step = 0;
    double inv_gamma = 1.0, power = 2.0 / 3.0, min_value = 0.0, max_value = 0.9999;
  };
  Ema(const std::vector<Var>& params, Options options);
  explicit Ema(const std::vector<Var>& params) : Ema(params, Options{}) {}
  // Averages into `averaged` (handles on another model's parameters, which start as copies of
  // `params`): the averaged model is then saved, loaded and run as any model.
  Ema(const std::vector<Var>& params, std::vector<Tensor> averaged, Options options);
  void Update(const std::vector<Var>& params);
  // The update after optimisation step `step` (0-based), for a run resumed at that step.
  void UpdateAt(const std::vector<Var>& params, int64_t step) {
    step_ = step;
    Update(params);
  }
  double Decay(int64_t optimization_step) const;
  const std::vector<Tensor>& averaged() const { return shadow_; }
  double last_decay() const { return last_decay_; }

 private:
  Options o_;
  std::vector<Tensor> shadow_;
  int64_t step_ = 0;
  double last_decay_ = 0.0;
};

}  // namespace g2p
