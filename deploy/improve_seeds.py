#!/usr/bin/env python3
"""One table over several deploy/improve.sh run folders (one seed each): improve_seeds.py DIR...

Per row (BC mimic, DAgger mimic, the improvement, from scratch, teacher), from each folder's
score files (the `mimic-evaluator --once` lines improve.sh wrote: bc_final.txt, dagger_final.txt,
improved_final.txt, scratch_final.txt, teacher.txt): every seed's goal rate (steps per goal), the
mean with its 95% Student-t half-width over the seeds, the pooled goals over all the trials with
their 95% Wilson interval, the mean steps per goal and the stage's mean wall time. Markdown on
stdout; with --csv FILE also a CSV. A folder without a row's file leaves that cell empty, so a
missing stage shows rather than being averaged away. Standard library only.
"""
import argparse
import csv
import math
import os
import re
import sys

from dagger_table import mean_ci  # the mean and 95% t half-width over seeds, as dagger.sh's

ROWS = [("BC mimic", "bc_final.txt", "bc"), ("DAgger mimic", "dagger_final.txt", "dagger"),
        ("improvement", "improved_final.txt", "improve"),
        ("from scratch", "scratch_final.txt", "scratch"), ("teacher", "teacher.txt", None)]


def read_score(path):
    """The evaluator's key=value line, or None when the file is absent or holds no trials."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        fields = dict(re.findall(r"([a-z_]+)=([0-9.]+)", f.read()))
    try:
        return {"trials": int(fields["trials"]), "goal_pct": float(fields["goal_pct"]),
                "steps": float(fields["mean_goal_steps"])}
    except (KeyError, ValueError):
        sys.exit(f"improve_seeds: {path}: not an evaluator's score line "
                 "(trials=, goal_pct=, mean_goal_steps=)")


def wilson(goals, n, z=1.96):
    p = goals / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return 100 * (c - h), 100 * (c + h)


def improvement_label(folder):
    with open(os.path.join(folder, "table.md")) as f:
        text = f.read()
    return "BC term alone (Q weight 0)" if "| BC term alone (Q weight 0) |" in text \
        else "improved (PA-DDPG)"


def wall_s(folder, stage):
    path = os.path.join(folder, stage, "wall_ms") if stage else None
    if not path or not os.path.exists(path):
        return None
    with open(path) as f:
        return int(f.read().strip()) / 1000.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", help="deploy/improve.sh run folders, one per seed")
    ap.add_argument("--csv", help="also write the table as CSV to this file")
    args = ap.parse_args()
    for folder in args.folders:
        if not os.path.exists(os.path.join(folder, "table.md")):
            sys.exit(f"improve_seeds: {folder}: no table.md (not a finished improve.sh run)")
    names = [os.path.basename(os.path.normpath(f)) for f in args.folders]
    header = ["policy"] + names + ["mean ± 95% t", "pooled goals", "pooled 95% Wilson",
                                   "steps per goal", "stage wall time (s)"]
    table = []
    for label, file, stage in ROWS:
        if stage == "improve":  # improve.sh names it by its Q weight; old tables by PA-DDPG
            kinds = {improvement_label(f) for f in args.folders}
            label = kinds.pop() if len(kinds) == 1 else "improvement (the folders differ: " \
                + ", ".join(sorted(kinds)) + ")"
        scores = [read_score(os.path.join(f, file)) for f in args.folders]
        present = [s for s in scores if s]
        if not present:
            continue
        cells = [(f"{s['goal_pct']:.1f} ({s['steps']:.1f})" if s['goal_pct'] > 0 else "0.0 (-)")
                 if s else "-" for s in scores]
        m, hw = mean_ci([s["goal_pct"] for s in present])
        goals = sum(round(s["goal_pct"] * s["trials"] / 100) for s in present)
        trials = sum(s["trials"] for s in present)
        lo, hi = wilson(goals, trials)
        scoring = [s for s in present if s["goal_pct"] > 0]
        steps = (f"{sum(s['steps'] for s in scoring) / len(scoring):.1f}" if scoring else "-")
        walls = [w for w in (wall_s(f, stage) for f in args.folders) if w is not None]
        table.append([label] + cells + [
            f"{m:.1f}" if hw is None else f"{m:.1f} ± {hw:.1f}", f"{goals}/{trials}",
            f"{lo:.1f}-{hi:.1f}", steps, f"{sum(walls) / len(walls):.0f}" if walls else "-"])
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in table:
        print("| " + " | ".join(row) + " |")
    print("\nCells: goal % (steps per goal) on each folder's held-out trials; steps per goal is "
          "the mean over the seeds that scored.")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(table)


if __name__ == "__main__":
    main()
