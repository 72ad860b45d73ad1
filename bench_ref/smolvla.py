"""PyTorch transcription of learners/smolvla/vla_model.cc (the SmolVLA-like model), with its
parameter names, for `g2p bench learners`' smolvla workloads: LLaMA blocks (RMS norm, split-half
rotary positions, SwiGLU, no biases), SmolVLA's block-causal masks, the action expert
alternating joint and cross attention over the prefix's keys/values, eager attention as
LeRobot's eager_attention_forward."""
import math

import torch
import torch.nn as nn
import torch.nn.functional as F

RMS_EPS = 1e-5


def intermediate_size(hidden, multiplier=4, multiple_of=256):
    h = multiplier * (2 * hidden // 3)
    return multiple_of * ((h + multiple_of - 1) // multiple_of)


class RMSNorm(nn.Module):
    def __init__(self, d):
        super().__init__()
        self.weight = nn.Parameter(torch.ones(d))

    def forward(self, x):
        return x * torch.rsqrt(x.pow(2).mean(-1, keepdim=True) + RMS_EPS) * self.weight


class LlamaLayer(nn.Module):
    def __init__(self, hidden, attention, kv_in):
        super().__init__()
        self.input_layernorm, self.post_attention_layernorm = RMSNorm(hidden), RMSNorm(hidden)
        self.self_attn = nn.Module()
        self.self_attn.q_proj = nn.Linear(hidden, attention, bias=False)
        self.self_attn.k_proj = nn.Linear(kv_in, attention, bias=False)
        self.self_attn.v_proj = nn.Linear(kv_in, attention, bias=False)
        self.self_attn.o_proj = nn.Linear(attention, hidden, bias=False)
        inter = intermediate_size(hidden)
        self.mlp = nn.Module()
        self.mlp.gate_proj = nn.Linear(hidden, inter, bias=False)
        self.mlp.up_proj = nn.Linear(hidden, inter, bias=False)
        self.mlp.down_proj = nn.Linear(inter, hidden, bias=False)

    def finish(self, x, attended):
        h = x + self.self_attn.o_proj(attended)
        n = self.post_attention_layernorm(h)
        return h + self.mlp.down_proj(F.silu(self.mlp.gate_proj(n)) * self.mlp.up_proj(n))


def rope(x, pos, heads, max_wavelength=10000.0):
    """x [B, L, H·D], pos [B, L]: SmolVLA's apply_rope per head."""
    b, l, e = x.shape
    d = e // heads
    half = d // 2
    x = x.view(b, l, heads, d)
    timescale = max_wavelength ** ((2.0 / d) * torch.arange(half, dtype=torch.float32))
    rad = (pos[..., None].float() / timescale)[:, :, None, :]
    sin, cos = torch.sin(rad), torch.cos(rad)
    x1, x2 = x[..., :half], x[..., half:]
    return torch.cat([x1 * cos - x2 * sin, x2 * cos + x1 * sin], -1).reshape(b, l, e)


def attention(q, k, v, heads, allowed):
    """allowed: bool, broadcastable to [B, S, L]."""
    b, s, e = q.shape
    l, d = k.shape[1], e // heads
    q = q.view(b, s, heads, d).transpose(1, 2)
    k = k.view(b, l, heads, d).transpose(1, 2)
    v = v.view(b, l, heads, d).transpose(1, 2)
    w = torch.matmul(q, k.transpose(2, 3)) * d ** -0.5
    w = torch.where(allowed[:, None], w, torch.tensor(torch.finfo(w.dtype).min))
    return torch.matmul(F.softmax(w, -1), v).transpose(1, 2).reshape(b, s, e)


class Keypoints(nn.Module):
    """A 1×1 conv to K maps, the soft-argmax of each over the cell centres → (u, v)."""

    def __init__(self, channels, k):
        super().__init__()
        self.conv = nn.Conv2d(channels, k, 1)

    def forward(self, f):
        n, _, h, w = f.shape
        p = F.softmax(self.conv(f).flatten(2), -1)  # [B, K, HW]
        u = (torch.arange(w, dtype=torch.float32) + 0.5) / w
        v = (torch.arange(h, dtype=torch.float32) + 0.5) / h
        grid_u, grid_v = u.repeat(h), v.repeat_interleave(w)
        return torch.stack([(p * grid_u).sum(-1), (p * grid_v).sum(-1)], -1)


class VlaModel(nn.Module):
    def __init__(self, channels=40, image_tokens=32, keypoints=16, vocabulary=8, width=128, heads=4, layers=4,
                 every=2, expert_width=0.75, chunk=50, state_dim=32, action_dim=32):
        super().__init__()
        self.heads, self.layers, self.every, self.chunk = heads, layers, every, chunk
        e = int(width * expert_width)
        self.expert_hidden = e
        self.vlm_layers = nn.ModuleList([LlamaLayer(width, width, width) for _ in range(layers)])
        self.expert_layers = nn.ModuleList(
            [LlamaLayer(e, width, e if l % every == 0 else width) for l in range(layers)])
        self.embed_tokens = nn.Embedding(vocabulary, width)
        self.image_proj = nn.Linear(channels, width)
        self.image_pos_embed = nn.Parameter(torch.randn(image_tokens + 2 * keypoints, width) * 0.02)
        self.keypoints = nn.ModuleList([Keypoints(channels, keypoints) for _ in range(2)])
        self.keypoint_proj = nn.Linear(3, width)
        self.state_proj = nn.Linear(state_dim, width)
        self.action_in_proj = nn.Linear(action_dim, e)
        self.action_out_proj = nn.Linear(e, action_dim)
        self.action_time_mlp_in = nn.Linear(2 * e, e)
        self.action_time_mlp_out = nn.Linear(e, e)
        self.expert_norm = RMSNorm(e)
        self.width = width

    def embed(self, tokens, policy, wrist, words, state):
        n, scale = tokens.shape[0], math.sqrt(self.width)
        kps = []
        for cam, f in enumerate((policy, wrist)):
            uv = self.keypoints[cam](f)
            kps.append(self.keypoint_proj(torch.cat([uv, torch.full_like(uv[..., :1], float(cam))], -1)))
        img = torch.cat([self.image_proj(tokens)] + kps, 1) * scale + self.image_pos_embed
        lang = self.embed_tokens(words) * scale
        x = torch.cat([img, lang, self.state_proj(state)[:, None]], 1)
        att = torch.zeros(x.shape[1], dtype=torch.long)
        att[img.shape[1] + lang.shape[1]] = 1
        return x, att

    def prefix(self, tokens, policy, wrist, words, state):
        x, att = self.embed(tokens, policy, wrist, words, state)
        n, length = x.shape[:2]
        block = torch.cumsum(att, 0)
        allowed = (block[None, :] <= block[:, None]).expand(n, length, length)
        pos = torch.arange(length).expand(n, length)
        keys, values = [], []
        for l in range(self.layers):
            layer = self.vlm_layers[l]
            h = layer.input_layernorm(x)
            k, v = rope(layer.self_attn.k_proj(h), pos, self.heads), layer.self_attn.v_proj(h)
            if l % self.every == 0:
                keys.append(k)
                values.append(v)
            else:
                ex = self.expert_layers[l].self_attn
                keys.append(ex.k_proj(k))
                values.append(ex.v_proj(v))
            if l + 1 < self.layers:
                q = rope(layer.self_attn.q_proj(h), pos, self.heads)
                x = layer.finish(x, attention(q, k, v, self.heads, allowed))
        return keys, values, length

    def suffix(self, x_t, t):
        n, h, e = x_t.shape[0], x_t.shape[1], self.expert_hidden
        fraction = torch.linspace(0.0, 1.0, e // 2, dtype=torch.float64)
        period = 4e-3 * (4.0 / 4e-3) ** fraction
        angle = t[:, None].double() * (2 * math.pi / period)
        time = torch.cat([torch.sin(angle), torch.cos(angle)], -1).float()[:, None].expand(n, h, e)
        fused = self.action_time_mlp_in(torch.cat([self.action_in_proj(x_t), time], 2))
        return self.action_time_mlp_out(F.silu(fused))

    def velocity(self, prefix, x_t, t):
        keys, values, length = prefix
        y = self.suffix(x_t, t)
        n, h = y.shape[:2]
        joint = torch.cat([torch.ones(h, length, dtype=torch.bool), torch.ones(h, h, dtype=torch.bool).tril()], 1)
        joint, cross = joint.expand(n, h, length + h), torch.ones(n, 1, length, dtype=torch.bool)
        joint_pos = (length + torch.arange(h)).expand(n, h)
        cross_pos = torch.arange(h).expand(n, h)
        for l in range(self.layers):
            layer = self.expert_layers[l]
            hn = layer.input_layernorm(y)
            if l % self.every == 0:
                q = rope(layer.self_attn.q_proj(hn), joint_pos, self.heads)
                k = torch.cat([keys[l], rope(layer.self_attn.k_proj(hn), joint_pos, self.heads)], 1)
                v = torch.cat([values[l], layer.self_attn.v_proj(hn)], 1)
                a = attention(q, k, v, self.heads, joint)
            else:
                a = attention(rope(layer.self_attn.q_proj(hn), cross_pos, self.heads), keys[l], values[l], self.heads,
                              cross)
            y = layer.finish(y, a)
        return self.action_out_proj(self.expert_norm(y))

    @torch.no_grad()
    def sample(self, obs, noise, steps=10, cache=True):
        p = self.prefix(*obs)
        x, dt = noise.clone(), -1.0 / steps
        for s in range(steps):
            if not cache and s > 0:
                p = self.prefix(*obs)
            x = x + dt * self.velocity(p, x, torch.full((x.shape[0],), 1.0 + s * dt))
        return x


def smolvla_workloads(seconds, measure):
    """smolvla_train_sps (batch 32, threads as set), smolvla_infer_ms and _nocache_ms (1 thread)."""
    model = VlaModel()
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4, betas=(0.9, 0.95), weight_decay=1e-10)
    n, c = 32, 40

    def obs(b):
        return (torch.randn(b, 32, c), torch.rand(b, c, 16, 16), torch.rand(b, c, 16, 16),
                torch.tensor([[2, 3, 4, 5, 3, 6]] * b), torch.randn(b, 32))

    batch = obs(n)
    x_t, target = torch.randn(n, 50, 32), torch.randn(n, 50, 32)
    t = torch.distributions.Beta(1.5, 1.0).sample((n,)) * 0.999 + 0.001

    def train_step():
        v = model.velocity(model.prefix(*batch), x_t, t)
        loss = F.mse_loss(v[..., :7], target[..., :7])
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()

    out = {"smolvla_train_sps": measure(train_step, n, seconds)}
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    one, noise = obs(1), torch.randn(1, 50, 32)
    model.eval()
    out["smolvla_infer_ms"] = 1000.0 / measure(lambda: model.sample(one, noise, 10, True), 1, seconds)
    out["smolvla_infer_nocache_ms"] = 1000.0 / measure(lambda: model.sample(one, noise, 10, False), 1, seconds)
    torch.set_num_threads(threads)
    return out
