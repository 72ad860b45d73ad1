// The workloads of `g2p bench core`, the same as bench_ref/core_workloads.py runs in PyTorch so
// the two can be held side by side:
//   heads_train_sps        affordance heads (C=384), batch 64 of [384,16,16] features, the four
//                          pre-training loss terms, Adam;
//   heads_train_embedded_sps  the same at the pipeline's shape (the embedded backbone's C=40,
//                          batch 32): what `g2p pretrain` is held against (g2p only);
//   heads_infer_sps        the same heads, forward only, batch 64;
//   transformer_train_sps  TransformerEncoder, 4 post-norm layers, d_model 256, 8 heads, ff 1024,
//                          74 tokens, batch 32, dropout 0, a linear head on the first 20 tokens to
//                          a 20×7 action chunk, L1 loss, AdamW;
//   backbone_infer_fps     the learned backbone (shipped weights) on one 128×128 frame, 1 thread;
//                          embedded_infer_fps beside it (g2p only);
//   gemm_gflops            float32 1024×1024×1024 through the core's MatMul.
#pragma once

#include <string>

namespace g2p::bench {

struct CoreResults {
  double heads_train_sps = 0, heads_train_embedded_sps = 0, heads_infer_sps = 0, transformer_train_sps = 0,
         backbone_infer_fps = 0, embedded_infer_fps = 0, gemm_gflops = 0;
  int threads = 0;
};

// Runs every workload, or only the one whose key is `only` (others stay 0); an unknown key throws.
CoreResults RunCoreWorkloads(double min_seconds, const std::string& only = "");
std::string ToJson(const CoreResults& r);
std::string ToTable(const CoreResults& r);

}  // namespace g2p::bench
