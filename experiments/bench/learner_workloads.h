// `g2p bench learners`: the learners' speed.
//   act_train_sps            ACT training samples/s with affordance injection (the Scratch/Ours
//                            shape: heads on the policy camera's 16×16 features, K = 3 tokens +
//                            the sub-goal token), batch 32, the default widths, features given
//                            (as training reads them from the encoded demos)
//   act_target_only_train_sps  the same without the affordance branch
//   act_infer_ms             one policy step: the backbone on both 128×128 frames + ACT with
//                            injection, batch 1 (milliseconds)
//   diffusion_train_sps      Diffusion Policy training samples/s at its defaults, Target-Only,
//                            batch 64, features given; one AdamW step and the EMA update
//   diffusion_infer_ms       one action sequence on one thread: the conditioning from given
//                            features, then 8 DDIM steps of the UNet at batch 1 (milliseconds)
//   smolvla_train_sps        the SmolVLA-like model's flow-matching training samples/s at its
//                            defaults, Target-Only, batch 32, features given; one AdamW step
//   smolvla_infer_ms         one chunk on one thread: the prefix once, 10 Euler steps of the
//                            action expert over its cached keys/values (milliseconds)
//   smolvla_infer_nocache_ms the same recomputing the prefix at every step (what the cache saves)
//   rollout_steps_per_s      20-Hz control steps/s of a learned ACT policy with injection acting in
//                            bottle_on_cabinet on one thread (physics, renders, backbone, policy)
//   rollout_learned_steps_per_s  the same with the learned backbone (`learned`) on both cameras
//   *_train_gflops           the FLOP rate of each training workload's GEMMs (GemmCount: 2 per
//                            multiply-add of every matmul, linear layer and im2col convolution of
//                            one step, forward and backward, at the measured speed)
//   gemm_gflops              a 1024³ GEMM in the same process at the same threads, when any
//                            training workload ran; *_train_of_gemm is the first over this
// bench_ref/learner_workloads.py runs the ACT, Diffusion Policy and SmolVLA workloads in PyTorch with the
// same shapes.
#pragma once

#include <string>

namespace g2p::bench {

struct LearnerResults {
  double act_train_sps = 0, act_target_only_train_sps = 0, act_infer_ms = 0, rollout_steps_per_s = 0,
         rollout_learned_steps_per_s = 0;
  double diffusion_train_sps = 0, diffusion_infer_ms = 0;
  double smolvla_train_sps = 0, smolvla_infer_ms = 0, smolvla_infer_nocache_ms = 0;
  double act_train_gflops = 0, act_target_only_train_gflops = 0, diffusion_train_gflops = 0, smolvla_train_gflops = 0,
         gemm_gflops = 0;
  int threads = 0;
};

// only: run the workloads whose key starts with it ("diffusion": both diffusion keys); "" all.
LearnerResults RunLearnerWorkloads(double min_seconds, const std::string& only = "");
std::string ToJson(const LearnerResults& r);
std::string ToTable(const LearnerResults& r);

}  // namespace g2p::bench
