#!/usr/bin/env python3
"""PyTorch cross-check of loadkit's nets layers, driven by tests/nets/torch_crosscheck_test.cc.

    /usr/bin/python3 tests/nets/torch/cross_check.py CASE FILE

FILE holds named float32 arrays written by the C++ test: inputs and loadkit's outputs.
This script recomputes the outputs with torch (float32, 1 thread) and compares them:
|loadkit - torch| <= atol + rtol * |torch| elementwise, with the tolerances in TOL below
(also listed in docs/nets.md). Exit 0: all agree; 1: a mismatch (printed); 77: no torch.
"""
import struct
import sys

try:
    import torch
    import torch.nn.functional as F
except ImportError:
    print("cross_check: torch not importable by %s; skipping" % sys.executable)
    sys.exit(77)

TOL = {  # case: (atol, rtol)
    "linear": (1e-5, 1e-4),
    "conv": (1e-5, 1e-4),
    "attention": (1e-5, 1e-4),
    "contrastive": (1e-5, 1e-4),
    "adam": (1e-7, 1e-5),
    "clip": (1e-7, 1e-6),
}


def read(path):
    arrays = {}
    with open(path, "rb") as f:
        if f.read(4) != b"LKTC":
            raise SystemExit("cross_check: bad magic in %s" % path)
        (count,) = struct.unpack("<I", f.read(4))
        for _ in range(count):
            (nl,) = struct.unpack("<I", f.read(4))
            name = f.read(nl).decode()
            (nd,) = struct.unpack("<I", f.read(4))
            dims = struct.unpack("<%dI" % nd, f.read(4 * nd))
            n = 1
            for d in dims:
                n *= d
            data = struct.unpack("<%df" % n, f.read(4 * n))
            arrays[name] = torch.tensor(data, dtype=torch.float32).reshape(dims)
    return arrays


def leaf(t):
    return t.clone().requires_grad_(True)


def case_linear(a):
    x, w, b = leaf(a["x"]), leaf(a["w"]), leaf(a["b"])
    y = F.linear(x, w, b)
    y.backward(a["dy"])
    return {"y": y, "dx": x.grad, "dw": w.grad, "db": b.grad}


def case_conv(a):
    stride, pad = int(a["meta"][0]), int(a["meta"][1])
    x = leaf(a["x"].permute(0, 3, 1, 2).contiguous())  # NHWC -> NCHW
    w = leaf(a["w"].permute(0, 3, 1, 2).contiguous())  # [O,ky,kx,C] -> [O,C,ky,kx]
    b = leaf(a["b"])
    y = F.conv2d(x, w, b, stride=stride, padding=pad)
    y.backward(a["dy"].permute(0, 3, 1, 2))
    return {"y": y.permute(0, 2, 3, 1), "dx": x.grad.permute(0, 2, 3, 1),
            "dw": w.grad.permute(0, 2, 3, 1), "db": b.grad}


def case_attention(a):
    q, k, v = leaf(a["q"]), leaf(a["k"]), leaf(a["v"])
    mask = a["mask"]
    s = q @ k.transpose(1, 2) / q.shape[-1] ** 0.5
    s = s.masked_fill((mask == 0).unsqueeze(1), float("-inf"))
    out = torch.softmax(s, dim=-1) @ v
    out.backward(a["dout"])
    return {"out": out, "dq": q.grad, "dk": k.grad, "dv": v.grad}


def case_contrastive(a):
    tau, cap, hard = float(a["meta"][0]), float(a["meta"][1]), float(a["meta"][2]) != 0.0
    pred = leaf(a["pred"])
    raw = torch.einsum("rd,rkd->rk", pred, a["cands"]) / tau
    # nets::CapMode: kHard clamps, kSoft is cap * tanh(x / cap)
    logits = torch.clamp(raw, max=cap) if hard else cap * torch.tanh(raw / cap)
    loss = F.cross_entropy(logits, torch.zeros(pred.shape[0], dtype=torch.long))
    loss.backward()
    return {"loss": loss.reshape(1), "dpred": pred.grad}


def case_adam(a):
    lr, b1, b2, eps = [float(v) for v in a["meta"]]
    w = torch.nn.Parameter(a["w0"].clone())
    opt = torch.optim.Adam([w], lr=lr, betas=(b1, b2), eps=eps)
    for g in a["grads"]:
        w.grad = g.clone()
        opt.step()
    st = opt.state[w]
    return {"w": w.detach(), "m": st["exp_avg"], "v": st["exp_avg_sq"]}


def case_clip(a):
    p1, p2 = torch.nn.Parameter(torch.zeros_like(a["g1"])), torch.nn.Parameter(torch.zeros_like(a["g2"]))
    p1.grad, p2.grad = a["g1"].clone(), a["g2"].clone()
    total = torch.nn.utils.clip_grad_norm_([p1, p2], float(a["meta"][0]))
    return {"g1c": p1.grad, "g2c": p2.grad, "total": total.reshape(1)}


def main():
    case, path = sys.argv[1], sys.argv[2]
    torch.set_num_threads(1)
    a = read(path)
    ref = globals()["case_" + case](a)
    atol, rtol = TOL[case]
    ok = True
    for name, t in ref.items():
        mine = a["out_" + name]
        t = t.detach().reshape(mine.shape)
        err = (mine - t).abs()
        bound = atol + rtol * t.abs()
        worst = float((err - bound).max())
        print("%s.%s: max abs err %.3g (atol %g, rtol %g)" % (case, name, float(err.max()), atol, rtol))
        if worst > 0:
            ok = False
            i = int((err - bound).argmax())
            print("  MISMATCH at flat index %d: loadkit %r torch %r" % (i, float(mine.reshape(-1)[i]), float(t.reshape(-1)[i])))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
