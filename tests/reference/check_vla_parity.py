#!/usr/bin/python3
"""The SmolVLA-like model against its PyTorch transcription (bench_ref/smolvla.py, which the
speed comparison runs): PyTorch's initialisation, with the RMS norms' weights moved off 1, writes
its state dict (renamed to learners/smolvla/'s names), inputs and velocity as safetensors;
`vla_parity` loads the weights by name, runs the same inputs and compares (1e-4 relative).
Usage: check_vla_parity.py VLA_PARITY SRC TMP"""
import os
import subprocess
import sys

import torch

exe, src, tmp = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(src, "bench_ref"))
sys.path.insert(0, os.path.join(src, "tests", "reference"))
from smolvla import VlaModel  # noqa: E402
from safetensors_io import save_safetensors  # noqa: E402

torch.manual_seed(0)
c, tok, kp, vocab, width, heads, layers, chunk, sd, ad = 6, 4, 2, 7, 16, 2, 3, 5, 8, 4
model = VlaModel(c, tok, kp, vocab, width, heads, layers, 2, 0.75, chunk, sd, ad).eval()
with torch.no_grad():
    for name, p in model.named_parameters():
        if "norm" in name:
            p.add_(0.3 * torch.randn_like(p))
n = 2
tokens, policy, wrist = torch.randn(n, tok, c), torch.rand(n, c, 16, 16), torch.rand(n, c, 16, 16)
words, state = torch.tensor([[2, 3, 6], [5, 1, 4]]), torch.randn(n, sd)
x_t, t = torch.randn(n, chunk, ad), torch.tensor([0.9, 0.2])
with torch.no_grad():
    expected = model.velocity(model.prefix(tokens, policy, wrist, words, state), x_t, t)


def ours(name):
    for a, b in (("vlm_layers.", "vlm.layers."), ("expert_layers.", "expert.layers."),
                 ("embed_tokens.", "vlm.embed_tokens."), ("expert_norm.", "expert.norm."),
                 ("keypoints.0.conv.", "keypoints_policy."), ("keypoints.1.conv.", "keypoints_wrist.")):
        if name.startswith(a):
            return b + name[len(a):]
    return name


tensors = {f"model.{ours(k)}": v for k, v in model.state_dict().items()}
tensors.update({"input.tokens": tokens, "input.policy": policy, "input.wrist": wrist, "input.words": words.float(),
                "input.state": state, "input.x_t": x_t, "input.t": t, "expected": expected})
path = os.path.join(tmp, "vla_parity.safetensors")
save_safetensors(path, tensors)
subprocess.run([exe, path] + [str(v) for v in (c, tok, kp, vocab, width, heads, layers)], check=True)
