#!/usr/bin/env python3
"""Per-epoch curves of learner runs: a markdown table and an SVG figure (issue 11).

Reads each run folder's learner/train.jsonl (one line per epoch, with the `tensors` diagnostics)
and evaluator/evaluations.jsonl (the goal rate of each snapshot; with --snapshot-every above an
epoch's minibatches there is one snapshot per epoch).

  bench/learner/epoch_curves.py [--svg OUT.svg] LABEL=RUN_DIR [LABEL=RUN_DIR ...]
"""
import argparse
import json
import math
import os


def load(run):
    epochs = {}
    with open(os.path.join(run, "learner", "train.jsonl")) as f:
        for line in f:
            j = json.loads(line)
            epochs[j["epoch"]] = {"train": j}
    path = os.path.join(run, "evaluator", "evaluations.jsonl")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                j = json.loads(line)
                e = j.get("epoch", 0)
                if e in epochs:
                    epochs[e]["goal_pct"] = j["goal_pct"]
    return [dict(epoch=e, **epochs[e]) for e in sorted(epochs)]


def tensor(row, name):
    for t in row["train"].get("tensors", []):
        if t["name"] == name:
            return t
    return {}


def table(label, rows):
    out = [f"**{label}**", "",
           "| epoch | lr | goal % | held-out softmax | held-out Turn acc % | held-out Euclidean | "
           "kick angle part | train softmax | trunk.1 ‖Δw‖ | trunk.1 ‖w‖ | trunk.3 softmax / Euclidean grad | "
           "param.weight RMS step |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = r["train"]
        h = t["heldout"]
        t1 = tensor(r, "trunk.1.weight")
        t3 = tensor(r, "trunk.3.weight")
        pw = tensor(r, "param.weight")
        goal = r.get("goal_pct")
        ratio = (t3.get("softmax_grad_norm", 0) / t3["euclidean_grad_norm"]
                 if t3.get("euclidean_grad_norm") else float("nan"))
        out.append(
            f"| {r['epoch']} | {t.get('learning_rate', 1.0):g} | "
            f"{'' if goal is None else f'{goal:.0f}'} | {h['softmax_loss']:.4f} | "
            f"{100 * h['action_accuracy'][1]:.1f} | "
            f"{h['euclidean_loss']:.1f} | {h.get('param_euclidean', [0] * 6)[5]:.1f} | "
            f"{t['train']['softmax_loss']:.4f} | {t1.get('update_norm', 0):.1f} | "
            f"{t1.get('weight_norm', 0):.1f} | {ratio:.4f} | "
            f"{pw.get('delta_rms', 0) * t.get('learning_rate', 1.0):.2e} |")
    return "\n".join(out)


def svg(runs, path):
    # Panels side by side: goal %, softmax losses, trunk.1 weight norm and update per epoch.
    panels = [("goal % (100 trials)", lambda r: r.get("goal_pct"), False),
              ("training softmax loss (epoch mean)",
               lambda r: r["train"]["train"]["softmax_loss"], False),
              ("held-out softmax loss", lambda r: r["train"]["heldout"]["softmax_loss"], False),
              ("trunk.1 weight norm ‖w‖", lambda r: tensor(r, "trunk.1.weight").get("weight_norm"),
               False),
              ("trunk.1 update per epoch ‖Δw‖ (log)",
               lambda r: tensor(r, "trunk.1.weight").get("update_norm"), True)]
    colors = ["#c0392b", "#2471a3", "#1e8449", "#7d3c98"]
    w, h, pad = 230, 200, 45
    width = len(panels) * (w + pad) + pad
    height = h + 2 * pad + 20 * len(runs)
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
         f'font-family="sans-serif" font-size="11">',
         f'<rect width="{width}" height="{height}" fill="white"/>']
    max_epoch = max(r["epoch"] for _, rows in runs for r in rows)
    for p, (title, get, log) in enumerate(panels):
        x0 = pad + p * (w + pad)
        y0 = pad
        vals = [get(r) for _, rows in runs for r in rows if get(r) is not None]
        lo, hi = min(vals), max(vals)
        if log:
            lo, hi = math.log10(max(lo, 1e-9)), math.log10(hi)
        if hi == lo:
            hi = lo + 1
        span = hi - lo
        lo -= 0.05 * span
        hi += 0.05 * span
        s.append(f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#888"/>')
        s.append(f'<text x="{x0 + w / 2}" y="{y0 - 8}" text-anchor="middle">{title}</text>')
        for k in range(5):
            v = lo + (hi - lo) * k / 4
            y = y0 + h - h * k / 4
            lab = f"{10 ** v:.3g}" if log else f"{v:.3g}"
            s.append(f'<text x="{x0 - 4}" y="{y + 4}" text-anchor="end">{lab}</text>')
            s.append(f'<line x1="{x0}" x2="{x0 + w}" y1="{y}" y2="{y}" stroke="#eee"/>')
        for e in range(0, max_epoch + 1, 5):
            x = x0 + w * e / max_epoch
            s.append(f'<text x="{x}" y="{y0 + h + 14}" text-anchor="middle">{e}</text>')
        s.append(f'<text x="{x0 + w / 2}" y="{y0 + h + 28}" text-anchor="middle">epoch</text>')
        for i, (_, rows) in enumerate(runs):
            pts = []
            for r in rows:
                v = get(r)
                if v is None:
                    continue
                if log:
                    v = math.log10(max(v, 1e-9))
                pts.append((x0 + w * r["epoch"] / max_epoch, y0 + h - h * (v - lo) / (hi - lo)))
            if pts:
                d = " ".join(f"{x:.1f},{y:.1f}" for x, y in pts)
                s.append(f'<polyline points="{d}" fill="none" stroke="{colors[i % 4]}" '
                         f'stroke-width="1.5"/>')
                for x, y in pts:
                    s.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="2" fill="{colors[i % 4]}"/>')
    for i, (label, _) in enumerate(runs):
        y = h + 2 * pad + 10 + 20 * i
        s.append(f'<line x1="{pad}" x2="{pad + 20}" y1="{y}" y2="{y}" stroke="{colors[i % 4]}" '
                 f'stroke-width="2"/>')
        s.append(f'<text x="{pad + 26}" y="{y + 4}">{label}</text>')
    s.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(s) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--svg")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    runs = []
    for spec in a.runs:
        label, _, path = spec.partition("=")
        runs.append((label, load(path)))
    for label, rows in runs:
        print(table(label, rows))
        print()
    if a.svg:
        svg(runs, a.svg)


if __name__ == "__main__":
    main()
