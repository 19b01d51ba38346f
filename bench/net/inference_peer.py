#!/usr/bin/env python3
"""PyTorch's single-state inference on the paper's unified network, the peer of
mimic-net-bench --inference: the same layers (58-1000-512-200-64, leaky ReLU 0.01, a 4-way and a
6-way linear head), one state per call under torch.no_grad(), one thread.

Usage: bench/net/inference_peer.py [SECONDS]      (Debian's python3-torch)
"""
import platform
import sys
import time

import torch

seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
torch.set_num_threads(1)
torch.manual_seed(3)
layers = []
sizes = [58, 1000, 512, 200, 64]
for a, b in zip(sizes, sizes[1:]):
    layers += [torch.nn.Linear(a, b), torch.nn.LeakyReLU(0.01)]
trunk = torch.nn.Sequential(*layers)
heads = torch.nn.Linear(64, 10)  # the 4 logits and 6 parameters, stacked
x = torch.randn(64, 58)
cpu = "unknown"
try:
    with open("/proc/cpuinfo") as f:
        cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
except (OSError, StopIteration):
    cpu = platform.processor() or cpu
with torch.no_grad():
    for i in range(200):
        heads(trunk(x[i % 64:i % 64 + 1]))
    calls = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        for i in range(50):
            out = heads(trunk(x[i % 64:i % 64 + 1]))
            action = int(torch.argmax(out[0, :4]))
        calls += 50
    elapsed = time.perf_counter() - start
print(f"peer=pytorch-{torch.__version__} cpu=\"{cpu}\" threads=1 act_per_s={calls / elapsed:.0f} "
      f"act_us={1e6 * elapsed / calls:.2f}")
