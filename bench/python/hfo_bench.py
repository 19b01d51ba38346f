#!/usr/bin/python3
"""Steps per second of mimic_hfo from Python on the empty goal (1v0): HFO's agent loop on one
embedded environment (getState, act, step per step: what an HFO agent pays), the same loop over
UDP against a mimic-server in synch mode (HFO's own architecture: a server, a trainer and the
agent exchanging datagrams every cycle; the in-run peer), and the batch of N embedded
environments stepped from numpy. Prints the CPU and one line per case.

Usage: PYTHONPATH=build/python bench/python/hfo_bench.py [--seconds S] [--batch N ...]
           [--server-bin build/sim/server/mimic-server]"""
import argparse
import math
import os
import platform
import socket
import subprocess
import time

import numpy as np

import mimic_hfo as hfo


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def single(seconds, task, server_addr="embedded", port=6000):
    env = hfo.HFOEnvironment(task=task, seed=1)
    env.connectToServer(hfo.LOW_LEVEL_FEATURE_SET, server_port=port, server_addr=server_addr)
    steps, trials = 0, 0
    start = time.perf_counter()
    deadline = start + seconds
    while time.perf_counter() < deadline:
        for _ in range(1000):
            state = env.getState()
            if state[12] > 0:
                env.act(hfo.KICK, 100.0, math.degrees(math.atan2(state[13], state[14])))
            else:
                env.act(hfo.DASH, 80.0, math.degrees(math.atan2(state[51], state[52])))
            if env.step() != hfo.IN_GAME:
                trials += 1
            steps += 1
    elapsed = time.perf_counter() - start
    env.act(hfo.QUIT)
    env.step()
    return steps / elapsed, trials


def free_udp_pair():
    for port in range(23000 + os.getpid() % 5000, 32000, 2):
        try:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as a, \
                 socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as b:
                a.bind(("127.0.0.1", port))
                b.bind(("127.0.0.1", port + 1))
            return port
        except OSError:
            continue
    raise RuntimeError("no free UDP ports")


def over_server(server_bin, seconds, task):
    port = free_udp_pair()
    server = subprocess.Popen(
        [server_bin, f"server::port={port}", f"server::coach_port={port + 1}", "server::synch_mode=true",
         "server::coach=true", "server::fullstate_l=true", "server::fullstate_r=true",
         "--log-level", "warn"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(0.3)
        return single(seconds, task, "127.0.0.1", port)
    finally:
        server.terminate()
        server.wait(10)


def batch(n, seconds, task):
    env = hfo.BatchEnvironment(n, task=task, seed=1)
    actions = np.full(n, hfo.DASH, dtype=np.int32)
    params = np.zeros((n, 6), dtype=np.float32)
    params[:, 0] = 80.0
    obs = env.states()
    steps = 0
    start = time.perf_counter()
    deadline = start + seconds
    while time.perf_counter() < deadline:
        for _ in range(100):
            # Toward the ball, vectorised: the batch's point is that the policy is numpy's.
            params[:, 1] = np.degrees(np.arctan2(obs[:, 51], obs[:, 52]))
            obs, status = env.step(actions, params)
            steps += n
    return steps / (time.perf_counter() - start)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--batch", type=int, nargs="*", default=[1, 16, 64])
    ap.add_argument("--task", default="empty-goal")
    ap.add_argument("--server-bin", default="build/sim/server/mimic-server",
                    help="mimic-server for the UDP case (skipped when it is not there)")
    args = ap.parse_args()
    print(f"cpu: {cpu_name()}  python: {platform.python_version()}  numpy: {np.__version__}  task: {args.task}")
    rate, trials = single(args.seconds, args.task)
    print(f"hfo_loop   envs=1    steps_per_s={rate:,.0f}  (getState + act + step; {trials} trials)")
    if os.path.exists(args.server_bin):
        rate, trials = over_server(args.server_bin, args.seconds, args.task)
        print(f"hfo_loop   udp       steps_per_s={rate:,.0f}  (the same loop against mimic-server; {trials} trials)")
    else:
        print(f"hfo_loop   udp       skipped: no {args.server_bin}")
    for n in args.batch:
        print(f"batch      envs={n:<4} steps_per_s={batch(n, args.seconds, args.task):,.0f}")


if __name__ == "__main__":
    main()
