#!/usr/bin/env python3
"""The DHEA-MECD networks in Python PyTorch, computing the same things the same way as the C++ plugin
(learners/dhea_mecd/network.cpp, same widths and layer order, same batched experts), so the speed ratio
measures the framework, not the algorithm. Prints the median greedy-action latency (batch 1) and the
median training update (batch 64: target pass, critic loss and step, actor loss and step) per preset.

Run with Debian's python3-torch:  OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/peer/dhea_mecd_peer.py
(`--json`: one JSON object {"torch": version, "presets": {"9": {"action_ms", "update_ms"}, ...}}).
"""
import json
import math
import sys
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

PRESETS = {9: (3, 2, 2, 2), 18: (5, 4, 5, 4), 27: (9, 5, 9, 4), 36: (12, 8, 12, 4)}
D, TOK, HEADS, FFN, PROJ, Z, ACT_H, N, K, EH, KEY, ND, NC = 64, 48, 6, 96, 128, 64, 64, 5, 2, 64, 16, 5, 4


def fast_tanh(x):
    """tanh as 2 sigmoid(2x) - 1 on large tensors, as the C++ fastTanh (this build's tanh is slow)."""
    return torch.tanh(x) if x.numel() < 8192 else torch.sigmoid(x * 2).mul(2).sub_(1)


def zero_state_gru(gates, b_hn, H, t_gates=None):
    """GRU cell from h = 0 with folded r/u biases; with t_gates also the forward-mode tangent."""
    ru = torch.sigmoid(gates[..., : 2 * H])
    r, u = ru[..., :H], ru[..., H:]
    n = fast_tanh(torch.addcmul(gates[..., 2 * H :], r, b_hn))
    h = torch.addcmul(n, u, n, value=-1)
    if t_gates is None:
        return h, None
    t_ru = ru * (1 - ru) * t_gates[..., : 2 * H]
    t_r, t_u = t_ru[..., :H], t_ru[..., H:]
    t_n = (1 - n * n) * torch.addcmul(t_gates[..., 2 * H :], t_r, b_hn)
    return h, t_n * (1 - u) - t_u * n


class Residual(nn.Module):
    def __init__(self, n_in, gelu):
        super().__init__()
        self.input = nn.Linear(n_in, D)
        self.layers = nn.ModuleList([nn.Linear(D, D) for _ in range(2)])
        self.norms = nn.ModuleList([nn.LayerNorm(D) for _ in range(2)])
        self.gelu = gelu

    def forward(self, x):
        h = self.input(x)
        for lin, norm in zip(self.layers, self.norms):
            pre = lin(h)
            h = norm(h + (F.gelu(pre) if self.gelu else F.relu(pre)))
        return h


class Motion(nn.Module):
    def __init__(self, n_in):
        super().__init__()
        self.lins = nn.ModuleList([nn.Linear(n_in if i == 0 else D, D) for i in range(2)])
        self.norms = nn.ModuleList([nn.GroupNorm(8, D) for _ in range(2)])

    def forward(self, x):
        for lin, norm in zip(self.lins, self.norms):
            pre = lin(x)
            x = norm(pre * torch.sigmoid(pre))
        return x


class Noise(nn.Module):
    def __init__(self, n_in):
        super().__init__()
        self.lins = nn.ModuleList([nn.Linear(n_in if i == 0 else D, D) for i in range(2)])
        self.norms = nn.ModuleList([nn.BatchNorm1d(D) for _ in range(2)])

    def forward(self, x):
        for lin, norm in zip(self.lins, self.norms):
            x = norm(F.relu(lin(x)))
        return x


class TokenAttention(torch.autograd.Function):
    """softmax(Q K^T / sqrt(d_h)) V on [L, d_h, rows] operands with the backward written out, as the
    C++ TokenAttention (broadcast products summed over an outer dimension instead of a bmm per row)."""

    @staticmethod
    def forward(ctx, q, k, v, scale):
        a = torch.softmax((q.unsqueeze(1) * k.unsqueeze(0)).sum(2).mul_(scale), 1)
        ctx.save_for_backward(q, k, v, a)
        ctx.scale = scale
        return (a.unsqueeze(2) * v.unsqueeze(0)).sum(1)

    @staticmethod
    def backward(ctx, d_o):
        q, k, v, a = ctx.saved_tensors
        d_a = (d_o.unsqueeze(1) * v.unsqueeze(0)).sum(2)
        d_v = (a.unsqueeze(2) * d_o.unsqueeze(1)).sum(0)
        d_s = (a * (d_a - (d_a * a).sum(1, keepdim=True))).mul_(ctx.scale)
        return (d_s.unsqueeze(2) * k.unsqueeze(0)).sum(1), (d_s.unsqueeze(2) * q.unsqueeze(1)).sum(0), d_v, None


class SelfAttention(nn.Module):
    """Eq. 18-20 exactly as learners/dhea_mecd/network.cpp computes them (one in-projection, per-head
    softmax on the [L, d_h, batch x heads] layout, out-projection), so both sides run the same operations."""

    def __init__(self, dim, heads):
        super().__init__()
        self.in_proj, self.out_proj, self.heads, self.dim = nn.Linear(dim, 3 * dim), nn.Linear(dim, dim), heads, dim

    def forward(self, T):
        L, B, H = T.shape[0], T.shape[1], self.heads
        dh = self.dim // H
        qkv = self.in_proj(T).view(L, B, 3, H, dh).permute(2, 0, 4, 1, 3).reshape(3, L, dh, B * H)
        o = TokenAttention.apply(qkv[0], qkv[1], qkv[2], 1 / math.sqrt(dh))
        return self.out_proj(o.view(L, dh, B, H).permute(0, 2, 3, 1).reshape(L, B, self.dim))


def fast_dropout(x, p, training):
    """Inverted dropout with a splitmix64 mask seeded by one draw from torch's generator, as the C++
    fastDropout (bernoulli_ draws element by element); the stream is computed with int64 tensor ops."""
    if not training or p <= 0:
        return x
    n = x.numel()
    seed = int(torch.randint(-(2**63), 2**63 - 1, (1,), dtype=torch.int64))
    r = seed + torch.arange((n + 3) // 4, dtype=torch.int64) * -7046029254386353131  # 0x9E3779B97F4A7C15
    r = (r ^ ((r >> 30) & 0x3FFFFFFFF)) * -4658895280553007687  # 0xBF58476D1CE4E5B9
    r = (r ^ ((r >> 27) & 0x1FFFFFFFFF)) * -7723592293110705685  # 0x94D049BB133111EB
    r = r ^ ((r >> 31) & 0x1FFFFFFFF)
    u = torch.stack([(r >> (16 * j)) & 0xFFFF for j in range(4)], 1).reshape(-1)[:n]
    mask = (u >= round(p * 65536)).to(x.dtype).mul_(1 / (1 - p))
    return x * mask.view(x.shape)


class Encoder(nn.Module):
    def __init__(self, groups):
        super().__init__()
        self.groups = list(groups)
        self.space, self.motion = Residual(groups[0], True), Motion(groups[1])
        self.barrier, self.noise = Residual(groups[2], False), Noise(groups[3])
        self.tokens = nn.ModuleList([nn.Linear(D, TOK) for _ in range(4)])
        self.attention = SelfAttention(TOK, HEADS)
        self.ffn1, self.ffn2, self.ffn3 = nn.Linear(TOK, FFN), nn.Linear(FFN, FFN), nn.Linear(FFN, TOK)
        self.ffn_norm = nn.LayerNorm(TOK)
        self.p1, self.p2, self.p3 = nn.Linear(4 * TOK, PROJ), nn.Linear(PROJ, PROJ), nn.Linear(PROJ, Z)
        self.n1, self.n2 = nn.LayerNorm(PROJ), nn.LayerNorm(PROJ)

    def forward(self, s):
        parts = torch.split(s, self.groups, 1)
        h = [self.space(parts[0]), self.motion(parts[1]), self.barrier(parts[2]), self.noise(parts[3])]
        T = torch.stack([t(x) for t, x in zip(self.tokens, h)], 0)
        M = self.attention(T)
        Zt = self.ffn_norm(self.ffn3(fast_dropout(F.gelu(self.ffn2(F.gelu(self.ffn1(M)))), 0.1, self.training))) + M
        zf = Zt.permute(1, 0, 2).reshape(s.shape[0], 4 * TOK)
        h1 = self.n1(F.gelu(self.p1(zf)))
        h2 = self.n2(fast_dropout(F.gelu(self.p2(h1)), 0.1, self.training))
        return self.p3(h2)


class Actor(nn.Module):
    def __init__(self):
        super().__init__()
        self.gru = nn.GRUCell(Z, ACT_H)
        self.fc1, self.fc2, self.out = nn.Linear(ACT_H, ACT_H), nn.Linear(ACT_H, ACT_H), nn.Linear(ACT_H, NC)
        self.mask = torch.cat([torch.ones(2 * ACT_H), torch.zeros(ACT_H)])

    def forward(self, z):
        # Linear output bounded by inverting gradients in the update (actor_output: inverting_gradients).
        g = self.gru
        bias = torch.addcmul(g.bias_ih, g.bias_hh, self.mask)
        h, _ = zero_state_gru(torch.addmm(bias, z, g.weight_ih.t()), g.bias_hh[2 * ACT_H :], ACT_H)
        return self.out(F.relu(self.fc2(F.relu(self.fc1(h)))))


class Experts(nn.Module):
    def __init__(self):
        super().__init__()
        b = 1 / math.sqrt(EH)
        u = lambda *shape: nn.Parameter(torch.empty(*shape).uniform_(-b, b))
        self.w_ih, self.b_ih, self.b_hh = u(N, Z + NC, 3 * EH), u(N, 3 * EH), u(N, 3 * EH)
        self.w1, self.b1, self.w2, self.b2 = u(N, EH, EH), u(N, EH), u(N, EH, ND), u(N, ND)
        self.p_scale, self.p_shift = nn.Parameter(torch.ones(N, Z)), nn.Parameter(torch.zeros(N, Z))
        self.p_w, self.bias = u(N, Z, ND), nn.Parameter(torch.zeros(N, ND))
        self.gate_w, self.keys, self.gate_b = u(Z, KEY), nn.Parameter(torch.randn(N, KEY)), nn.Parameter(torch.zeros(N))
        self.mask = torch.cat([torch.ones(2 * EH), torch.zeros(EH)])

    def gates_z(self, z):
        w_z = self.w_ih[:, :Z].permute(1, 0, 2).reshape(Z, N * 3 * EH)
        bias = torch.addcmul(self.b_ih, self.b_hh, self.mask)
        return torch.mm(z, w_z).view(-1, N, 3 * EH).permute(1, 0, 2) + bias.unsqueeze(1)

    def hidden(self, gi):
        h, _ = zero_state_gru(gi, self.b_hh[:, 2 * EH :].unsqueeze(1), EH)
        return F.relu(torch.baddbmm(self.b1.unsqueeze(1), h, self.w1))

    def perception(self, z):
        f = fast_tanh(torch.addcmul(self.p_shift.unsqueeze(1), z.unsqueeze(0), self.p_scale.unsqueeze(1)))
        return torch.baddbmm(self.bias.unsqueeze(1), f, self.p_w)

    def weights(self, z):
        zn = F.layer_norm(z, (Z,))
        g = torch.matmul(torch.matmul(zn, self.gate_w), self.keys.t()) / math.sqrt(KEY) + self.gate_b
        vals, idx = g.topk(K, 1)
        return torch.softmax(torch.full_like(g, float("-inf")).scatter(1, idx, vals), 1)

    def forward(self, z, c):
        """Q_final(z, d, c) for every d from one pass over all of c."""
        gi = self.gates_z(z) + torch.matmul(c.unsqueeze(0), self.w_ih[:, Z:])
        q = torch.baddbmm(self.b2.unsqueeze(1), self.hidden(gi), self.w2) + self.perception(z)
        alpha = self.weights(z)
        return (alpha.t().unsqueeze(2) * q).sum(0), alpha

    def masked(self, z, c):
        """Q_final(z, d, c_d) for every d: pass d sees only its own parameter (param_masking)."""
        B = z.shape[0]
        w_c = F.pad(self.w_ih[:, Z:], (0, 0, 0, ND - NC))
        c_pad = F.pad(c, (0, ND - NC))
        gi = torch.addcmul(self.gates_z(z).unsqueeze(1), c_pad.t().unsqueeze(0).unsqueeze(3), w_c.unsqueeze(2))
        gi = gi.reshape(N, ND * B, 3 * EH)
        h = self.hidden(gi).view(N * ND, B, EH)
        w2_d = self.w2.permute(0, 2, 1).reshape(N * ND, EH, 1)
        mlp = torch.bmm(h, w2_d).view(N, ND, B).permute(0, 2, 1) + self.b2.unsqueeze(1)
        q = mlp + self.perception(z)
        alpha = self.weights(z)
        return (alpha.t().unsqueeze(2) * q).sum(0), alpha


    @torch.no_grad()
    def taken_with_gradient(self, z, c, d):
        """Q_final(z_j, d_j, c_{j,d_j}) and dQ/dc by the same written-out forward mode as the C++."""
        pick = F.one_hot(d, ND)[:, :NC].to(c.dtype)
        w_c = self.w_ih[:, Z:]
        gi = self.gates_z(z) + torch.matmul((c * pick).unsqueeze(0), w_c)
        h, t_h = zero_state_gru(gi, self.b_hh[:, 2 * EH :].unsqueeze(1), EH, torch.matmul(pick.unsqueeze(0), w_c))
        pre1 = torch.baddbmm(self.b1.unsqueeze(1), h, self.w1)
        t_a1 = torch.bmm(t_h, self.w1) * (pre1 > 0)
        q_i = torch.baddbmm(self.b2.unsqueeze(1), F.relu(pre1), self.w2) + self.perception(z)
        alpha = self.weights(z).t().unsqueeze(2)
        col = d.unsqueeze(1)
        q = (alpha * q_i).sum(0).gather(1, col).squeeze(1)
        t_q = (alpha * torch.bmm(t_a1, self.w2)).sum(0).gather(1, col)
        return q, pick * t_q


def mask_others(c, d):
    return c * F.one_hot(d, ND)[:, :NC].to(c.dtype)


def median_ms(fn, repeats):
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times)


def main():
    torch.set_num_threads(1)
    torch.manual_seed(1)
    as_json = "--json" in sys.argv[1:]
    results = {}
    if not as_json:
        print("preset  action_ms  update_ms  (Python PyTorch %s, 1 thread)" % torch.__version__)
    for preset, groups in PRESETS.items():
        enc, act, exp = Encoder(groups), Actor(), Experts()
        tenc, tact, texp = Encoder(groups), Actor(), Experts()
        for t in (tenc, tact, texp):
            t.eval()
        # foreach Adam: Python's multi-tensor optimizer, the counterpart of the C++ flat buffers.
        critic_opt = torch.optim.Adam(list(enc.parameters()) + list(exp.parameters()), 1e-3, foreach=True)
        actor_opt = torch.optim.Adam(act.parameters(), 1e-3, foreach=True)
        S = sum(groups)
        s1 = torch.rand(1, S)

        def action():
            with torch.inference_mode():
                enc.eval(); act.eval(); exp.eval()
                z = enc(s1)
                c = act(z).clamp(-1, 1)
                q, _ = exp.masked(z, c)
                return int(q.argmax(1)), c

        s, s2, c = torch.rand(64, S), torch.rand(64, S), torch.rand(64, NC) * 2 - 1
        d, r, disc, w = torch.randint(0, ND, (64,)), torch.randn(64), torch.full((64,), 0.95**3), torch.ones(64)
        critic_params = list(enc.parameters()) + list(exp.parameters())
        target_params = list(tenc.parameters()) + list(texp.parameters())
        online_actor, target_actor = list(act.parameters()), list(tact.parameters())

        def update():
            with torch.inference_mode():
                z2 = tenc(s2)
                q2, _ = texp.masked(z2, tact(z2).clamp(-1, 1))
                y = r + disc * q2.max(1).values
            y = y.clone()
            enc.train(); exp.train(); act.train()
            z = enc(s)
            q_all, alpha = exp(z, mask_others(c, d))
            q = q_all.gather(1, d.unsqueeze(1)).squeeze(1)
            td = y - q
            loss = (w * td.pow(2)).mean()
            imp = alpha.sum(0)
            loss = loss + 0.01 * imp.var(unbiased=False) / (imp.mean().pow(2) + 1e-9)
            critic_opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(critic_params, 1.0)
            critic_opt.step()
            # Actor: Eq. 35 with the replayed d, dQ/dc in forward mode, bounded by inverting gradients.
            zf = z.detach()
            c_mu = act(zf)
            c_now = c_mu.detach()
            q_mu, dq = exp.taken_with_gradient(zf, c_now, d)
            dq = dq / 64
            room = torch.where(dq > 0, (1 - c_now) / 2, (c_now + 1) / 2)
            actor_opt.zero_grad()
            c_mu.backward(-dq * room)
            torch.nn.utils.clip_grad_norm_(online_actor, 1.0)
            actor_opt.step()
            with torch.no_grad():  # soft target updates, tau 0.005, as fused multi-tensor ops
                for tp, op in ((target_params, critic_params), (target_actor, online_actor)):
                    torch._foreach_mul_(tp, 0.995)
                    torch._foreach_add_(tp, op, alpha=0.005)
            return td.detach().abs()

        results[str(preset)] = {"action_ms": median_ms(action, 300), "update_ms": median_ms(update, 60)}
        if not as_json:
            print("%6d  %9.3f  %9.3f" % (preset, results[str(preset)]["action_ms"], results[str(preset)]["update_ms"]))
    if as_json:
        print(json.dumps({"torch": torch.__version__, "presets": results}))


if __name__ == "__main__":
    main()
