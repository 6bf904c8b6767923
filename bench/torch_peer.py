#!/usr/bin/env python3
"""PyTorch peer of `loadkit bench nets`: the same Attentive Object-DQN update, timed in torch.

    /usr/bin/python3 bench/torch_peer.py --preset paper --loadkit build/loadkit

Builds the network of nets/models.cc (paper or compact preset, attention variant) in
PyTorch, runs forward + backward (from a fixed dQ) + clip_grad_norm_ + Adam at batch 50 x 20
objects with torch.set_num_threads(1), and prints one JSON line. With --loadkit it also runs
`loadkit bench nets --json` on the same machine and reports torch_ms / loadkit_ms.
"""
import argparse
import json
import subprocess
import sys
import time

try:
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
except ImportError:
    print("torch_peer: torch is not importable by %s (use /usr/bin/python3)" % sys.executable)
    sys.exit(77)

PRESETS = {
    # (ego convs, ego fc, obj convs, obj fc, loc hidden, loc out, q hidden, d_k)
    "paper": ([(32, 8, 4, 0), (64, 4, 2, 0), (64, 3, 1, 0)], 512,
              [(32, 4, 2, 1), (64, 4, 2, 1), (64, 4, 2, 1)], 512, 256, 256, 256, 64),
    "compact": ([(16, 8, 4, 0), (32, 4, 2, 0)], 256,
                [(16, 4, 4, 0), (32, 4, 2, 1)], 128, 64, 64, 128, 32),
}


def encoder(convs, fc_out, side):
    layers, c, h = [], 1, side
    for out, k, s, p in convs:
        layers += [nn.Conv2d(c, out, k, s, p), nn.LeakyReLU(0.01)]
        c, h = out, (h + 2 * p - k) // s + 1
    layers += [nn.Flatten(), nn.Linear(c * h * h, fc_out), nn.LeakyReLU(0.01)]
    return nn.Sequential(*layers)


def mlp(sizes):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(nn.LeakyReLU(0.01))
    return nn.Sequential(*layers)


class AODQN(nn.Module):
    def __init__(self, preset, patch=32):
        super().__init__()
        ec, ef, oc, of, lh, lo, qh, dk = PRESETS[preset]
        self.ego = encoder(ec, ef, 84)
        self.obj = encoder(oc, of, patch)
        self.loc = nn.Sequential(nn.Linear(6, lh), nn.LeakyReLU(0.01), nn.Linear(lh, lo),
                                 nn.LeakyReLU(0.01))
        dctx = ef + lo
        self.wq1, self.wk1 = nn.Linear(of, dk), nn.Linear(of, dk)
        self.wq2, self.wk2 = nn.Linear(dctx, dk), nn.Linear(of, dk)
        self.q_int = mlp([2 * of + dctx, qh, qh, 8])
        self.q_nav = mlp([dctx + of, qh, qh, 8])
        self.dk = dk

    def forward(self, ego, loc, patches, mask):
        B, N = mask.shape
        ctx = torch.cat([self.ego(ego), self.loc(loc)], dim=1)
        z = self.obj(patches.reshape(B * N, 1, patches.shape[-2], patches.shape[-1]))
        z = z.reshape(B, N, -1)
        neg = (mask == 0).unsqueeze(1)
        s1 = self.wq1(z) @ self.wk1(z).transpose(1, 2) / self.dk ** 0.5
        a1 = torch.softmax(s1.masked_fill(neg, float("-inf")), dim=-1) @ z
        s2 = self.wq2(ctx).unsqueeze(1) @ self.wk2(z).transpose(1, 2) / self.dk ** 0.5
        a2 = (torch.softmax(s2.masked_fill(neg, float("-inf")), dim=-1) @ z).squeeze(1)
        qi = self.q_int(torch.cat([z, a1, ctx.unsqueeze(1).expand(B, N, ctx.shape[1])], dim=2))
        qn = self.q_nav(torch.cat([ctx, a2], dim=1))
        return qi, qn


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--preset", default="paper", choices=sorted(PRESETS))
    ap.add_argument("--batch", type=int, default=50)
    ap.add_argument("--objects", type=int, default=20)
    ap.add_argument("--updates", type=int, default=5)
    ap.add_argument("--loadkit", help="path to the loadkit binary: also run it and report the ratio")
    a = ap.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    net = AODQN(a.preset)
    opt = torch.optim.Adam(net.parameters(), lr=1.8e-5)
    B, N = a.batch, a.objects
    ego = torch.rand(B, 1, 84, 84)
    loc = torch.rand(B, 6) * 2 - 1
    patches = torch.rand(B, N, 32, 32)
    mask = torch.ones(B, N)
    dqi = (torch.rand(B, N, 8) * 2 - 1) * 0.01
    dqn = (torch.rand(B, 8) * 2 - 1) * 0.01

    def update():
        opt.zero_grad(set_to_none=False)
        qi, qn = net(ego, loc, patches, mask)
        torch.autograd.backward([qi, qn], [dqi, dqn])
        nn.utils.clip_grad_norm_(net.parameters(), 0.076)
        opt.step()

    update()
    t0, c0 = time.perf_counter(), time.thread_time()
    for _ in range(a.updates):
        update()
    ms = (time.perf_counter() - t0) * 1000 / a.updates
    cpu_ms = (time.thread_time() - c0) * 1000 / a.updates  # 1 torch thread = this thread
    out = {"bench": "torch_peer", "preset": a.preset, "batch": B, "objects": N,
           "updates": a.updates, "torch": torch.__version__, "threads": torch.get_num_threads(),
           "params": sum(p.numel() for p in net.parameters()), "ms_per_update": round(ms, 3), "cpu_ms_per_update": round(cpu_ms, 3)}
    if a.loadkit:
        r = subprocess.run([a.loadkit, "bench", "nets", "--json", "--preset", a.preset,
                            "--batch", str(B), "--objects", str(N), "--updates", str(a.updates)],
                           check=True, capture_output=True, text=True)
        lk = json.loads(r.stdout)
        out["loadkit_ms_per_update"] = lk["ms_per_update"]
        out["loadkit_params"] = lk["params"]
        out["loadkit_cpu_ms_per_update"] = lk["cpu_ms_per_update"]
        out["torch_over_loadkit"] = round(ms / lk["ms_per_update"], 3)
        out["torch_over_loadkit_cpu"] = round(cpu_ms / lk["cpu_ms_per_update"], 3)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
