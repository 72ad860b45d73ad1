#!/usr/bin/env python3
"""PyTorch reference for `g2p bench core`: the same four workloads, the same JSON keys.

Run it with Debian's python3-torch on the OpenMP OpenBLAS (bench_ref/run_core.sh sets that up):
    OPENBLAS_CORETYPE=SkylakeX /usr/bin/python3 bench_ref/core_workloads.py --threads 2
"""
import argparse
import json
import math
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


def up(x):
    return F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=False)


def upsampled_conv3x3(a, conv):
    """conv(up(a)) as learners/affordance/heads.cc computes it: each tap's channel mixing on the
    small grid (a 1x1 conv to 9·O channels), those maps upsampled, then summed shifted."""
    o, c = conv.weight.shape[:2]
    taps = conv.weight.reshape(o, c, 9).permute(2, 0, 1).reshape(9 * o, c, 1, 1)
    z = F.pad(up(F.conv2d(a, taps)), (1, 1, 1, 1))
    n, h, w = z.shape[0], z.shape[2] - 2, z.shape[3] - 2
    z = z.view(n, 9, o, h + 2, w + 2)
    y = sum(z[:, t, :, t // 3:t // 3 + h, t % 3:t % 3 + w] for t in range(9))
    return y + conv.bias.view(1, o, 1, 1)


class AffordanceHeads(nn.Module):
    """The heads of docs/design.md, with the checkpoint names of learners/affordance/heads.h.
    same_algebra=True computes the contact head in the order g2p does (equal in real arithmetic);
    the default is the literal upsample-then-convolve order."""

    def __init__(self, c, same_algebra=False):
        super().__init__()
        self.same_algebra = same_algebra
        self.contact = nn.Module()
        self.contact.conv1 = nn.Conv2d(c, 128, 3, padding=1)
        self.contact.conv2 = nn.Conv2d(128, 64, 3, padding=1)
        self.contact.head = nn.Conv2d(64, 1, 1)
        self.subgoal = nn.Module()
        self.subgoal.fc1 = nn.Linear(c, 256)
        self.subgoal.fc2 = nn.Linear(256, 256)
        self.subgoal.fc3 = nn.Linear(256, 9)

    def forward(self, f):
        a = F.relu(self.contact.conv1(f))
        if self.same_algebra:
            heatmap = up(self.contact.head(F.relu(upsampled_conv3x3(a, self.contact.conv2))))[:, 0]
        else:
            heatmap = self.contact.head(up(F.relu(self.contact.conv2(up(a)))))[:, 0]
        g = f.mean(dim=(2, 3))
        subgoal = self.subgoal.fc3(F.relu(self.subgoal.fc2(F.relu(self.subgoal.fc1(g)))))
        return heatmap, subgoal


def gram_schmidt(x):
    a1, a2 = x[:, 0:3], x[:, 3:6]
    b1 = a1 / a1.norm(dim=1, keepdim=True)
    b2 = a2 - (b1 * a2).sum(1, keepdim=True) * b1
    b2 = b2 / b2.norm(dim=1, keepdim=True)
    return b1, b2, torch.cross(b1, b2, dim=1)


def geodesic(a, b, eps=1e-6):
    ra, rb = gram_schmidt(a), gram_schmidt(b)
    trace = sum((x * y).sum(1) for x, y in zip(ra, rb))
    return torch.acos(torch.clamp((trace - 1) / 2, -1 + eps, 1 - eps))


def soft_argmax(logits):
    n, h, w = logits.shape
    p = F.softmax(logits.reshape(n, -1), dim=1).reshape(n, h, w)
    xs = (torch.arange(w, dtype=logits.dtype) + 0.5) / w
    ys = (torch.arange(h, dtype=logits.dtype) + 0.5) / h
    return torch.stack([(p.sum(1) * xs).sum(1), (p.sum(2) * ys).sum(1)], dim=1)


def affordance_loss(heatmap, subgoal, t_heat, t_uv, t_sub):
    n = heatmap.shape[0]
    l_hm = -(F.log_softmax(heatmap.reshape(n, -1), 1) * t_heat.reshape(n, -1)).sum(1).mean()
    l_uv = ((soft_argmax(heatmap) - t_uv) ** 2).sum(1).mean()
    l_pos = ((subgoal[:, :3] - t_sub[:, :3]) ** 2).sum(1).mean()
    l_rot = geodesic(subgoal[:, 3:], t_sub[:, 3:]).mean()
    return l_hm + l_uv + l_pos + l_rot


def gaussian_targets(uv, size=64, sigma=2.0):
    c = torch.arange(size, dtype=torch.float32) + 0.5
    dx = c[None, None, :] - uv[:, 0, None, None] * size
    dy = c[None, :, None] - uv[:, 1, None, None] * size
    g = torch.exp(-(dx ** 2 + dy ** 2) / (2 * sigma ** 2))
    return g / g.sum(dim=(1, 2), keepdim=True)


def items_per_second(step, items, min_seconds, warmup=2, min_steps=3):
    for _ in range(warmup):
        step()
    start, steps = time.perf_counter(), 0
    while steps < min_steps or time.perf_counter() - start < min_seconds:
        step()
        steps += 1
    return items * steps / (time.perf_counter() - start)


def heads_train(sec, same_algebra=False):
    heads = AffordanceHeads(384, same_algebra)
    f = torch.randn(64, 384, 16, 16)
    uv = torch.rand(64, 2) * 0.9 + 0.05
    t_heat, t_sub = gaussian_targets(uv), torch.randn(64, 9)
    opt = torch.optim.Adam(heads.parameters(), lr=1e-4)

    def step():
        opt.zero_grad(set_to_none=True)
        affordance_loss(*heads(f), t_heat, uv, t_sub).backward()
        opt.step()

    return items_per_second(step, 64, sec)


def heads_infer(sec, same_algebra=False):
    heads = AffordanceHeads(384, same_algebra).eval()
    f = torch.randn(64, 384, 16, 16)

    def step():
        with torch.no_grad():
            heads(f)

    return items_per_second(step, 64, sec)


class ChunkTransformer(nn.Module):
    def __init__(self):
        super().__init__()
        layer = nn.TransformerEncoderLayer(256, 8, 1024, dropout=0.0, batch_first=True)
        self.encoder = nn.TransformerEncoder(layer, 4, enable_nested_tensor=False)
        self.head = nn.Linear(256, 7)

    def forward(self, x):
        return self.head(self.encoder(x)[:, :20])


def transformer_train(sec):
    model = ChunkTransformer()
    x, target = torch.randn(32, 74, 256), torch.randn(32, 20, 7)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4, weight_decay=1e-2)

    def step():
        opt.zero_grad(set_to_none=True)
        F.l1_loss(model(x), target).backward()
        opt.step()

    return items_per_second(step, 32, sec)


def gemm_gflops(sec):
    a, b = torch.randn(1024, 1024), torch.randn(1024, 1024)
    return items_per_second(lambda: torch.matmul(a, b), 2 * 1024 ** 3, sec) / 1e9


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    result = {
        "heads_train_sps": heads_train(args.seconds),
        "heads_infer_sps": heads_infer(args.seconds),
        "heads_train_same_algebra_sps": heads_train(args.seconds, True),
        "heads_infer_same_algebra_sps": heads_infer(args.seconds, True),
        "transformer_train_sps": transformer_train(args.seconds),
        "gemm_gflops": gemm_gflops(args.seconds),
        "threads": args.threads,
        "torch": torch.__version__,
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
