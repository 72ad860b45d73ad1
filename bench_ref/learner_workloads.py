#!/usr/bin/env python3
"""PyTorch reference for `g2p bench learners`: the same ACT training step (the same widths,
tokens, batch, affordance injection and loss) as learners/act/act_model.cc, and the same Diffusion
Policy training step (UNet, observation encoder, AdamW, EMA) and DDIM sampling loop as
learners/diffusion/, and the SmolVLA-like model's flow-matching step and cached sampling loop
(smolvla.py, as learners/smolvla/).

    OPENBLAS_CORETYPE=SkylakeX /usr/bin/python3 bench_ref/learner_workloads.py --threads 2
"""
import argparse
import json
import math
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

from core_workloads import AffordanceHeads
from diffusion_unet import ConditionalUnet1D
from smolvla import smolvla_workloads

B, T, C, H, D, HEADS, FF, LATENT, K = 32, 32, 40, 20, 128, 8, 512, 32, 3
PROPRIO = 18  # ee_pos 3, the rotation's first two columns 6, gripper 2, joints 7


class EncoderLayer(nn.Module):
    """Post-norm, positions added to queries and keys only (DETR's and ACT's layer)."""

    def __init__(self):
        super().__init__()
        self.attn = nn.MultiheadAttention(D, HEADS, dropout=0.0, batch_first=True)
        self.ff = nn.Sequential(nn.Linear(D, FF), nn.ReLU(), nn.Dropout(0.1), nn.Linear(FF, D))
        self.norm1, self.norm2, self.drop = nn.LayerNorm(D), nn.LayerNorm(D), nn.Dropout(0.1)

    def forward(self, x, pos):
        q = x + pos
        x = self.norm1(x + self.drop(self.attn(q, q, x, need_weights=False)[0]))
        return self.norm2(x + self.drop(self.ff(x)))


class DecoderLayer(nn.Module):
    def __init__(self):
        super().__init__()
        self.self_attn = nn.MultiheadAttention(D, HEADS, dropout=0.0, batch_first=True)
        self.cross_attn = nn.MultiheadAttention(D, HEADS, dropout=0.0, batch_first=True)
        self.ff = nn.Sequential(nn.Linear(D, FF), nn.ReLU(), nn.Dropout(0.1), nn.Linear(FF, D))
        self.norm1, self.norm2, self.norm3 = nn.LayerNorm(D), nn.LayerNorm(D), nn.LayerNorm(D)
        self.drop = nn.Dropout(0.1)

    def forward(self, x, memory, query_pos, pos):
        q = x + query_pos
        x = self.norm1(x + self.drop(self.self_attn(q, q, x, need_weights=False)[0]))
        x = self.norm2(x + self.drop(self.cross_attn(x + query_pos, memory + pos, memory, need_weights=False)[0]))
        return self.norm3(x + self.drop(self.ff(x)))


def topk_readout(logits, k=K, window=2, nms=4):
    """The readout's values: K NMS peaks of the logits, the global softmax's mass and mean cell
    in a window around each (positions held fixed: no gradient through the arg-max)."""
    n, h, w = logits.shape
    p = F.softmax(logits.reshape(n, -1), 1).reshape(n, h, w)
    out = []
    with torch.no_grad():
        flat = logits.detach().clone().reshape(n, -1)
    for _ in range(k):
        idx = flat.argmax(1)
        r, c = idx // w, idx % w
        rows, cols = [], []
        peaks = []
        for i in range(n):
            r0, r1, c0, c1 = max(0, r[i] - window), min(h, r[i] + window + 1), max(0, c[i] - window), min(w, c[i] + window + 1)
            win = p[i, r0:r1, c0:c1]
            s = win.sum()
            ys = (torch.arange(r0, r1, dtype=p.dtype) + 0.5) / h
            xs = (torch.arange(c0, c1, dtype=p.dtype) + 0.5) / w
            u = (win.sum(0) * xs).sum() / s
            v = (win.sum(1) * ys).sum() / s
            peaks.append(torch.stack([u, v, s]))
            flat[i].view(h, w)[max(0, r[i] - nms):r[i] + nms + 1, max(0, c[i] - nms):c[i] + nms + 1] = -1e30
        out.append(torch.stack(peaks))
    return torch.stack(out, 1)  # [n, K, 3]


class Act(nn.Module):
    def __init__(self, affordance):
        super().__init__()
        self.vae = nn.ModuleList([EncoderLayer() for _ in range(2)])
        self.encoder = nn.ModuleList([EncoderLayer() for _ in range(4)])
        self.decoder = DecoderLayer()
        self.cls = nn.Parameter(torch.randn(D))
        self.vae_pos = nn.Parameter(torch.randn(2 + H, D))
        extra = K + 1 if affordance else 0
        self.enc_pos = nn.Parameter(torch.randn(2 + T + extra, D))
        self.queries = nn.Parameter(torch.randn(H, D))
        self.vae_state, self.vae_action = nn.Linear(PROPRIO, D), nn.Linear(7, D)
        self.vae_out = nn.Linear(D, 2 * LATENT)
        self.state, self.latent, self.image = nn.Linear(PROPRIO, D), nn.Linear(LATENT, D), nn.Linear(C, D)
        self.head = nn.Linear(D, 7)
        self.affordance = affordance
        if affordance:
            self.heads = AffordanceHeads(C)
            self.aff_proj = nn.Linear(12, D)

    def forward(self, tokens, proprio, features, actions, noise):
        n = tokens.shape[0]
        x = torch.cat([self.cls.expand(n, 1, D), self.vae_state(proprio)[:, None], self.vae_action(actions)], 1)
        for l in self.vae:
            x = l(x, self.vae_pos)
        stats = self.vae_out(x[:, 0])
        mu, logvar = stats[:, :LATENT], stats[:, LATENT:]
        z = mu + torch.exp(0.5 * logvar) * noise
        parts = [self.latent(z)[:, None], self.state(proprio)[:, None], self.image(tokens)]
        if self.affordance:
            heatmap, delta = self.heads(features)
            peaks = topk_readout(heatmap)
            a = torch.cat([peaks, torch.zeros(n, K, 9)], 2)
            sg = torch.cat([torch.zeros(n, 3), delta], 1)[:, None]
            parts.append(self.aff_proj(torch.cat([a, sg], 1)))
        m = torch.cat(parts, 1)
        for l in self.encoder:
            m = l(m, self.enc_pos)
        y = self.decoder(torch.zeros(n, H, D), m, self.queries, self.enc_pos)
        pred = self.head(y)
        l1 = (pred - actions).abs().mean()
        kl = -0.5 * (1 + logvar - mu * mu - logvar.exp()).sum() / n
        return l1 + 10 * kl


class DiffusionObs(nn.Module):
    """learners/diffusion/diffusion_model.cc's conditioning: per camera and frame, 16 spatial-
    softmax keypoints and the mean feature → Linear → 64; then proprio; two frames."""

    def __init__(self, kp=16, feat=64):
        super().__init__()
        self.kp = nn.ModuleList([nn.Conv2d(C, kp, 1) for _ in range(2)])
        self.proj = nn.ModuleList([nn.Linear(2 * kp + C, feat) for _ in range(2)])

    def camera(self, f, i):
        n = f.shape[0]
        maps = F.softmax(self.kp[i](f).flatten(2), -1).reshape(n, -1, 16, 16)
        centres = (torch.arange(16, dtype=f.dtype) + 0.5) / 16
        u, v = (maps.sum(2) * centres).sum(-1), (maps.sum(3) * centres).sum(-1)
        return self.proj[i](torch.cat([torch.stack([u, v], -1).flatten(1), f.mean((2, 3))], 1))

    def forward(self, policy, wrist, proprio):
        n = proprio.shape[0]
        return torch.cat([self.camera(policy, 0).reshape(n, 2, -1), self.camera(wrist, 1).reshape(n, 2, -1),
                          proprio.reshape(n, 2, -1)], 2).reshape(n, -1)


def cosine_alphas_cumprod(steps=100):
    t = torch.arange(steps + 1, dtype=torch.float64) / steps
    bar = torch.cos((t + 0.008) / 1.008 * math.pi / 2) ** 2
    return torch.cumprod(1 - torch.clamp(1 - bar[1:] / bar[:-1], max=0.999), 0).float()


def diffusion_workloads(seconds):
    """diffusion_train_sps (batch 64, 2 threads as set) and diffusion_infer_ms (1 thread)."""
    obs, unet = DiffusionObs(), ConditionalUnet1D(7, 2 * (2 * 64 + PROPRIO))
    params = list(obs.parameters()) + list(unet.parameters())
    ema = [p.detach().clone() for p in params]
    opt = torch.optim.AdamW(params, lr=1e-4, betas=(0.95, 0.999), weight_decay=1e-6)
    acp = cosine_alphas_cumprod()
    n = 64
    policy, wrist, proprio = torch.rand(2 * n, C, 16, 16), torch.rand(2 * n, C, 16, 16), torch.randn(n, 2 * PROPRIO)
    actions, noise, t = torch.rand(n, 16, 7) * 2 - 1, torch.randn(n, 16, 7), torch.randint(0, 100, (n,))
    a = acp[t][:, None, None]
    noisy = a.sqrt() * actions + (1 - a).sqrt() * noise
    count = [0]

    def train_step():
        loss = F.mse_loss(unet(noisy, t, obs(policy, wrist, proprio)), noise)
        opt.zero_grad()
        loss.backward()
        opt.step()
        count[0] += 1
        decay = min(0.9999, 1 - (1 + max(0, count[0] - 1)) ** -0.75)
        with torch.no_grad():
            for e, p in zip(ema, params):
                e.mul_(decay).add_(p, alpha=1 - decay)

    out = {"diffusion_train_sps": measure(train_step, n, seconds)}
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    p1, w1, q1 = policy[:2], wrist[:2], proprio[:1]

    @torch.no_grad()
    def sample():  # DDIM, 8 steps, η = 0, x̂₀ clipped to [−1, 1]
        cond = obs(p1, w1, q1)
        x = torch.randn(1, 16, 7)
        for step in range(84, -1, -12):
            eps = unet(x, torch.tensor([step]), cond)
            a_t, a_prev = acp[step], acp[step - 12] if step >= 12 else torch.tensor(1.0)
            x0 = ((x - (1 - a_t).sqrt() * eps) / a_t.sqrt()).clamp(-1, 1)
            x = a_prev.sqrt() * x0 + (1 - a_prev).sqrt() * eps
        return x

    unet.eval()
    out["diffusion_infer_ms"] = 1000.0 / measure(sample, 1, seconds)
    torch.set_num_threads(threads)
    return out


def measure(step, items, seconds):
    for _ in range(2):
        step()
    n, t0 = 0, time.perf_counter()
    while n < 3 or time.perf_counter() - t0 < seconds:
        step()
        n += 1
    return n * items / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--only", default="", help="the workloads whose key starts with this (as g2p bench --only)")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    out = {"threads": a.threads, "torch": torch.__version__}
    wants = lambda *keys: any(k.startswith(a.only) for k in keys)
    for key, aff in (("act_train_sps", True), ("act_target_only_train_sps", False)):
        if not wants(key):
            continue
        model = Act(aff)
        opt = torch.optim.AdamW(model.parameters(), lr=1e-4, weight_decay=1e-4)
        tokens, proprio = torch.randn(B, T, C), torch.randn(B, PROPRIO)
        features, actions, noise = torch.rand(B, C, 16, 16), torch.randn(B, H, 7), torch.zeros(B, LATENT)

        def step():
            loss = model(tokens, proprio, features, actions, noise)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
            opt.step()

        out[key] = measure(step, B, a.seconds)
    if wants("diffusion_train_sps", "diffusion_infer_ms"):
        out.update(diffusion_workloads(a.seconds))
    if wants("smolvla_train_sps", "smolvla_infer_ms", "smolvla_infer_nocache_ms"):
        out.update(smolvla_workloads(a.seconds, measure))
    print(json.dumps({k: v for k, v in out.items() if k in ("threads", "torch") or k.startswith(a.only)}))


if __name__ == "__main__":
    main()
