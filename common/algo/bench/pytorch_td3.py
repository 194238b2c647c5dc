#!/usr/bin/python3
"""The PyTorch peer of `ubsrl-bench-learner --algo td3`: TD3 updates per second on one core.

Same update as common/algo (batch 512, 60-dim observations per robot, 2-dim actions, two
hidden layers of the given width, twin centralised critics, target smoothing, actor every
2nd update, Adam, soft targets), in fp32 and under CPU bf16 autocast (torch.autocast
"cpu", bfloat16: the products in bf16 through oneDNN, as ubsrl's precision "bf16", but
autocast also rounds the small output layers that ubsrl keeps in fp32). Gradient norms are
clipped at 10 as in ubsrl's default. Needs Debian's python3-torch (1.13); not part of the
build or the tests. PyTorch's fp32 products go through the system BLAS: install
libopenblas0-pthread too (without it, apt's --no-install-recommends leaves netlib's
reference BLAS, measured at 2.5 GFLOP/s). On the AVX-512 CPU of session 4 OpenBLAS detected
Haswell and its SkylakeX kernels were faster, so those figures used
OPENBLAS_CORETYPE=SKYLAKEX; on an AVX2-only CPU leave it unset (SkylakeX kernels fault):

    OPENBLAS_NUM_THREADS=1 taskset -c 0 \
      /usr/bin/python3 common/algo/bench/pytorch_td3.py [--seconds S] [--precision fp32|bf16|both]
"""
import argparse
import time

import torch
import torch.nn as nn


def mlp(i, h, o, out=None):
    layers = [nn.Linear(i, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(), nn.Linear(h, o)]
    if out is not None:
        layers.append(out)
    return nn.Sequential(*layers)


def measure(robots, width, bf16, seconds):
    torch.manual_seed(0)
    obs, act, batch = 60, 2, 512
    state = obs * robots
    joint = state + robots * act
    actors = [mlp(obs, width, act, nn.Tanh()) for _ in range(robots)]
    critics = [[mlp(joint, width, 1), mlp(joint, width, 1)] for _ in range(robots)]
    actor_t = [mlp(obs, width, act, nn.Tanh()) for _ in range(robots)]
    critic_t = [[mlp(joint, width, 1), mlp(joint, width, 1)] for _ in range(robots)]
    for a, t in zip(actors, actor_t):
        t.load_state_dict(a.state_dict())
    for c, t in zip(critics, critic_t):
        for x, y in zip(c, t):
            y.load_state_dict(x.state_dict())
    a_opt = [torch.optim.Adam(a.parameters(), lr=1e-4) for a in actors]
    c_opt = [torch.optim.Adam(list(c[0].parameters()) + list(c[1].parameters()), lr=1e-4)
             for c in critics]
    o = torch.randn(batch, robots, obs)
    o2 = torch.randn(batch, robots, obs)
    s, s2 = o.reshape(batch, state), o2.reshape(batch, state)
    a = torch.rand(batch, robots * act) * 2 - 1
    r = torch.randn(batch, robots)
    d = torch.zeros(batch, 1)
    w = torch.ones(batch, 1)
    step = [0]

    def autocast():
        return torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16)

    def update():
        # One autocast region per phase, so no phase reuses bf16 weight copies cast before
        # an optimizer step.
        with torch.no_grad(), autocast():
            nxt = []
            for k in range(robots):
                noise = (torch.randn(batch, act) * 0.2).clamp(-0.5, 0.5)
                nxt.append((actor_t[k](o2[:, k]).float() + noise).clamp(-1, 1))
            x2 = torch.cat([s2] + nxt, 1)
            targets = []
            for i in range(robots):
                q_t = torch.min(critic_t[i][0](x2), critic_t[i][1](x2)).float()
                targets.append(r[:, i:i + 1] + 0.99 * (1 - d) * q_t)
        x = torch.cat([s, a], 1)
        for i in range(robots):
            with autocast():
                loss = sum((w * (c(x).float() - targets[i]) ** 2).mean() for c in critics[i])
            c_opt[i].zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(
                list(critics[i][0].parameters()) + list(critics[i][1].parameters()), 10.0)
            c_opt[i].step()
        if step[0] % 2 == 0:
            for i in range(robots):
                with autocast():
                    acts = [a[:, k * act:(k + 1) * act] for k in range(robots)]
                    acts[i] = actors[i](o[:, i]).float()
                    q = critics[i][0](torch.cat([s] + acts, 1)).float()
                # dQ/da through the critic, parameter gradients of the actor only (the C++
                # update backpropagates the critic in kInputOnly mode).
                params = list(actors[i].parameters())
                grads = torch.autograd.grad(-q.mean(), params)
                for p, g in zip(params, grads):
                    p.grad = g
                torch.nn.utils.clip_grad_norm_(params, 10.0)
                a_opt[i].step()
            with torch.no_grad():
                for net, t in zip(actors + [c for cs in critics for c in cs],
                                  actor_t + [c for cs in critic_t for c in cs]):
                    for p, pt in zip(net.parameters(), t.parameters()):
                        pt.mul_(0.99).add_(p, alpha=0.01)
        step[0] += 1

    for _ in range(5):
        update()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        update()
        n += 1
    return n / (time.perf_counter() - t0)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--precision", choices=("fp32", "bf16", "both"), default="both")
    args = p.parse_args()
    torch.set_num_threads(1)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread")
    for bf16 in {"fp32": (False,), "bf16": (True,), "both": (False, True)}[args.precision]:
        for robots in (1, 3):
            for width in (64, 256):
                ups = measure(robots, width, bf16, args.seconds)
                print(f"pytorch td3 {'bf16' if bf16 else 'fp32'} robots {robots} width {width:3d}: "
                      f"{ups:8.1f} updates/s", flush=True)


if __name__ == "__main__":
    main()
