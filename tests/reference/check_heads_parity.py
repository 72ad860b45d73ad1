#!/usr/bin/python3
"""The heads' parity check: PyTorch's re-implementation of the heads of docs/design.md (the one in
bench_ref/core_workloads.py) writes a checkpoint as safetensors, `g2p affordance predict` loads it,
and the heatmap logits and sub-goals agree to 1e-4 relative. Usage: check_heads_parity.py G2P SRC TMP"""
import os
import subprocess
import sys

import numpy as np
import torch

g2p, src, tmp = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(src, "bench_ref"))
from core_workloads import AffordanceHeads  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from safetensors_io import save_safetensors  # noqa: E402


torch.manual_seed(0)
c = 40
heads = AffordanceHeads(c).eval()
ckpt = os.path.join(tmp, "torch_heads.safetensors")
save_safetensors(ckpt, heads.state_dict())
features = torch.rand(6, c, 16, 16)
np.save(os.path.join(tmp, "features.npy"), features.numpy())
subprocess.run([g2p, "affordance", "predict", "--checkpoint", ckpt, "--features-npy", os.path.join(tmp, "features.npy"),
                "--out", os.path.join(tmp, "pred")], check=True, stdout=subprocess.DEVNULL)
with torch.no_grad():
    heatmap, subgoal = heads(features)
ours_h = np.load(os.path.join(tmp, "pred", "heatmap.npy"))
ours_s = np.load(os.path.join(tmp, "pred", "subgoal.npy"))


def rel(a, b):
    return float(np.max(np.abs(a - b)) / max(1e-12, float(np.max(np.abs(b)))))


eh, es = rel(ours_h, heatmap.numpy()), rel(ours_s, subgoal.numpy())
print(f"heatmap max relative error {eh:.2e}, sub-goal {es:.2e}")
assert ours_h.shape == (6, 64, 64) and ours_s.shape == (6, 9)
assert eh < 1e-4 and es < 1e-4, (eh, es)
