#!/usr/bin/env python3
"""innik against PyTorch, one core each, interleaved rounds (optional; needs
python3-torch, never part of the tests).

The PyTorch side builds the same network (4 DOF, 6 RealNVP coupling blocks
with FrEIA's soft clamp, 2 hidden ReLU layers of W units per subnet, fixed
permutations), float32, and the same losses at batch 500: INN 2's literal
ex-post loss, INN 2 as committed (+ reconstruction + cycle through the arm's
forward kinematics) and INN 1's bidirectional MMD loss (+ reconstruction),
and times one Adam step on one thread with thread CPU time. The innik side
is build/bench/innik_train_bench / innik_inn_bench (thread CPU time
counters). Each round measures every case on both sides back to back; the
table gives the median over the rounds of innik ÷ PyTorch samples per second.

    /usr/bin/python3 bench/torch_compare.py [--rounds 5] [--build build]

Both sides use the same OpenBLAS and its kernel choice (OPENBLAS_CORETYPE
when set): the script prints which.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
import torch  # noqa: E402

torch.set_num_threads(1)
BATCH = 500
CLAMP = 2.0
LENGTHS = [0.5, 0.5, 0.5, 1.0]  # innik::paper_arm(4)


def subnet(d_in, d_out, width):
    net = torch.nn.Sequential(torch.nn.Linear(d_in, width), torch.nn.ReLU(),
                              torch.nn.Linear(width, width), torch.nn.ReLU(),
                              torch.nn.Linear(width, d_out))
    torch.nn.init.zeros_(net[-1].weight)
    torch.nn.init.zeros_(net[-1].bias)
    return net


class Inn(torch.nn.Module):
    def __init__(self, width, dim=4, blocks=6):
        super().__init__()
        g = torch.Generator().manual_seed(0)
        self.d1, self.d2 = dim // 2, dim - dim // 2
        self.net1 = torch.nn.ModuleList(subnet(self.d1, 2 * self.d2, width) for _ in range(blocks))
        self.net2 = torch.nn.ModuleList(subnet(self.d2, 2 * self.d1, width) for _ in range(blocks))
        self.perms = [torch.randperm(dim, generator=g) for _ in range(blocks - 1)]
        self.inv_perms = [torch.argsort(p) for p in self.perms]
        with torch.no_grad():  # a trained net, not the identity it starts as
            for p in self.parameters():
                p.add_(0.05 * torch.randn(p.shape, generator=g))

    @staticmethod
    def clamp(s):
        return CLAMP * (2 / math.pi) * torch.atan(s / CLAMP)

    def forward(self, x):
        for k in range(len(self.net1)):
            u1, u2 = x[:, :self.d1], x[:, self.d1:]
            r2 = self.net2[k](u2)
            v1 = u1 * torch.exp(self.clamp(r2[:, :self.d1])) + r2[:, self.d1:]
            r1 = self.net1[k](v1)
            v2 = u2 * torch.exp(self.clamp(r1[:, :self.d2])) + r1[:, self.d2:]
            x = torch.cat([v1, v2], 1)
            if k < len(self.perms):
                x = x[:, self.perms[k]]
        return x

    def inverse(self, y):
        for k in reversed(range(len(self.net1))):
            if k < len(self.perms):
                y = y[:, self.inv_perms[k]]
            v1, v2 = y[:, :self.d1], y[:, self.d1:]
            r1 = self.net1[k](v1)
            u2 = (v2 - r1[:, self.d2:]) * torch.exp(-self.clamp(r1[:, :self.d2]))
            r2 = self.net2[k](u2)
            u1 = (v1 - r2[:, self.d1:]) * torch.exp(-self.clamp(r2[:, :self.d1]))
            y = torch.cat([u1, u2], 1)
        return y


def fk(theta):
    phi = torch.cumsum(theta, 1)
    lengths = torch.tensor(LENGTHS)
    return torch.stack([(lengths * torch.cos(phi)).sum(1), (lengths * torch.sin(phi)).sum(1)], 1)


def mmd2(a, b, widths):
    """Biased MMD² with inverse multiquadric kernels (innik's mmd2), squared
    distances from Gram matrices as in Ardizzone et al.'s MMD_multiscale."""
    xx, yy, xy = a @ a.t(), b @ b.t(), a @ b.t()
    rx, ry = xx.diag().unsqueeze(0), yy.diag().unsqueeze(0)
    dxx, dyy, dxy = rx.t() + rx - 2 * xx, ry.t() + ry - 2 * yy, rx.t() + ry - 2 * xy
    total = 0
    for h2 in widths:
        total = total + (h2 / (h2 + dxx) + h2 / (h2 + dyy) - 2 * h2 / (h2 + dxy)).mean()
    return total


def loss(inn, recipe, theta, pose, noise):
    out = inn(theta)
    m = pose.shape[1]
    if recipe == "Bidirectional":
        l_y = ((out[:, :m] - pose) ** 2).sum(1).mean()
        target = torch.cat([pose, noise], 1)
        l_z = mmd2(torch.cat([out[:, :m].detach(), out[:, m:]], 1), target, [0.2, 1.5, 3.0])
        l_x = mmd2(inn.inverse(target), theta, [0.05, 0.2, 0.9])
        rec = inn.inverse(torch.cat([pose, out[:, m:]], 1))
        return 5 * l_y + 300 * l_z + 300 * l_x + ((rec - theta) ** 2).sum(1).mean()
    total = ((out[:, :m] - pose) ** 2).sum(1).mean() + (out[:, m:] ** 2).sum(1).mean()
    if recipe == "ExPost":
        z = out[:, m:]
        rec = inn.inverse(torch.cat([pose, z], 1))
        total = total + ((rec - theta) ** 2).sum(1).mean()
        borrowed = torch.roll(z.detach(), -1, 0)  # z of sample i + 1, held fixed
        cyc = inn.inverse(torch.cat([pose, borrowed], 1))
        total = total + ((fk(cyc) - pose) ** 2).sum(1).mean()
    return total


def cpu_seconds_per_call(f, min_seconds):
    f()
    calls, t0 = 0, time.thread_time()
    while True:
        f()
        calls += 1
        if time.thread_time() - t0 >= min_seconds:
            return (time.thread_time() - t0) / calls


def torch_train(recipe, width, min_seconds):
    g = torch.Generator().manual_seed(1)
    inn = Inn(width)
    opt = torch.optim.Adam(inn.parameters(), lr=1e-4)
    theta = (torch.rand(BATCH, 4, generator=g) * 2 - 1) * math.pi / 2
    pose = fk(theta)
    noise = torch.randn(BATCH, 2, generator=g)

    def step():
        opt.zero_grad()
        loss(inn, recipe, theta, pose, noise).backward()
        opt.step()
    return BATCH / cpu_seconds_per_call(step, min_seconds)


def torch_inverse(width, batch, min_seconds):
    inn = Inn(width)
    y = torch.randn(batch, 4, generator=torch.Generator().manual_seed(2)) * 0.5
    with torch.no_grad():
        return batch / cpu_seconds_per_call(lambda: inn.inverse(y), min_seconds)


def innik(build, program, filt, counter, min_time):
    out = subprocess.run([os.path.join(build, "bench", program), f"--benchmark_filter={filt}",
                          f"--benchmark_min_time={min_time}", "--benchmark_format=json"],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)["benchmarks"][0][counter]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--build", default="build")
    ap.add_argument("--min-seconds", type=float, default=0.5)
    ap.add_argument("--widths", default="128,256,512")
    a = ap.parse_args()
    try:
        core = torch.__config__.show()
    except Exception:  # noqa: BLE001
        core = "?"
    print(f"torch {torch.__version__}, OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')}, "
          f"load {os.getloadavg()[0]:.1f}", file=sys.stderr)
    del core
    cases = [(r, int(w)) for r in ["ExPostLiteral", "ExPost", "Bidirectional"]
             for w in a.widths.split(",")]
    ratios = {}
    for rnd in range(a.rounds):
        for recipe, width in cases:
            ours = innik(a.build, "innik_train_bench", f"^BM_TrainStep{recipe}/{width}$",
                         "cpu_samples_per_s", a.min_seconds)
            theirs = torch_train(recipe.replace("ExPostLiteral", "Literal"), width, a.min_seconds)
            ratios.setdefault((recipe, width), []).append((ours / theirs, ours, theirs))
            print(f"  {recipe} {width}: innik {ours:.4g}, torch {theirs:.4g}, ratio "
                  f"{ours / theirs:.2f}", file=sys.stderr, flush=True)
        for batch in [10, 10000]:
            us = innik(a.build, "innik_inn_bench", f"^BM_InnInverse/width:128/batch:{batch}$",
                       "inn_us", a.min_seconds)
            ours = batch / (us * 1e-6)
            theirs = torch_inverse(128, batch, a.min_seconds)
            ratios.setdefault(("inverse", batch), []).append((ours / theirs, ours, theirs))
            print(f"  inverse {batch}: innik {ours:.4g}, torch {theirs:.4g}, ratio "
                  f"{ours / theirs:.2f}", file=sys.stderr, flush=True)
        print(f"round {rnd + 1}/{a.rounds} done, load {os.getloadavg()[0]:.1f}", file=sys.stderr)
    print("| case | innik samples/s | PyTorch samples/s | ratio (median) | ratio range |")
    print("|---|---|---|---|---|")
    for (what, size), rs in ratios.items():
        med = statistics.median(r[0] for r in rs)
        ours = statistics.median(r[1] for r in rs)
        theirs = statistics.median(r[2] for r in rs)
        label = f"{what}, width {size}" if what != "inverse" else f"inverse pass, width 128, batch {size}"
        print(f"| {label} | {ours:.4g} | {theirs:.4g} | {med:.2f} | "
              f"{min(r[0] for r in rs):.2f}–{max(r[0] for r in rs):.2f} |")


if __name__ == "__main__":
    main()
