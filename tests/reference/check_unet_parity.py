#!/usr/bin/python3
"""Diffusion Policy's UNet against PyTorch: the transcription of the original in
bench_ref/diffusion_unet.py, with PyTorch's own initialisation, writes its state dict, inputs and
output as safetensors; `unet_parity` loads the weights by the original's names into
learners/diffusion/'s UNet, runs the same inputs and compares (1e-4 relative).
Usage: check_unet_parity.py UNET_PARITY SRC TMP"""
import os
import subprocess
import sys

import torch

exe, src, tmp = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(src, "bench_ref"))
sys.path.insert(0, os.path.join(src, "tests", "reference"))
from diffusion_unet import ConditionalUnet1D  # noqa: E402
from safetensors_io import save_safetensors  # noqa: E402

torch.manual_seed(0)
dims, dsed, cond = (16, 32, 64), 32, 20
unet = ConditionalUnet1D(7, cond, diffusion_step_embed_dim=dsed, down_dims=dims).eval()
with torch.no_grad():  # GroupNorm's affine parameters away from (1, 0), so they are tested too
    for name, p in unet.named_parameters():
        if ".block.1." in name:
            p.add_(0.3 * torch.randn_like(p))
sample, cond_v = torch.randn(3, 16, 7), torch.randn(3, cond)
timesteps = torch.tensor([0, 37, 99])
with torch.no_grad():
    expected = unet(sample, timesteps, cond_v)
tensors = {f"unet.{k}": v for k, v in unet.state_dict().items()}
tensors.update({"input.sample": sample, "input.timesteps": timesteps.float(), "input.global_cond": cond_v,
                "expected": expected})
path = os.path.join(tmp, "unet_parity.safetensors")
save_safetensors(path, tensors)
subprocess.run([exe, path, ",".join(map(str, dims)), str(dsed), str(cond)], check=True)
