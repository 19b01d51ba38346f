#!/usr/bin/env python3
"""The table of a deploy/dagger.sh run folder: table.md and table.csv.

Rows are rounds: round k's row is the snapshot trained through round k (behaviour cloning for
k = 0), scored by the arm's evaluator on the seed's held-out trials. Per arm and round: tuples
in the dataset when the round's training ended, the goal rate (mean and 95% Student-t half-width
over seeds), the outcome counts per seed (means), and the wall time from the arm's start to that
snapshot. The teacher's figures are on the same trials. Standard library only.
"""
import csv
import datetime
import json
import math
import os
import re
import sys

T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
       9: 2.262, 10: 2.228, 15: 2.131, 20: 2.086, 30: 2.042}


def mean_ci(values):
    n = len(values)
    if n == 0:
        return None, None
    m = sum(values) / n
    if n == 1:
        return m, None
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    t = next((T95[d] for d in sorted(T95) if n - 1 <= d), 1.96)
    return m, t * sd / math.sqrt(n)


def cell(values, decimals=1):
    m, hw = mean_ci(values)
    if m is None:
        return "-"
    return f"{m:.{decimals}f}" if hw is None else f"{m:.{decimals}f} ± {hw:.{decimals}f}"


def stamp(line):
    """Seconds of a log line's timestamp (the daemons' local time; only differences are used)."""
    t = line.split(" ", 1)[0]
    return datetime.datetime.strptime(t, "%Y-%m-%dT%H:%M:%S.%f").timestamp()


def pairs(text):
    return {k: v for k, v in re.findall(r"([a-z_]+)=(\S+)", text)}


def load_arm(path):
    """{round: {tuples, wall_s, goal_pct, captured, out_of_bounds, out_of_time, trials}}."""
    rows = {}
    log = os.path.join(path, "learner.log")
    evals = os.path.join(path, "evaluator", "evaluations.jsonl")
    if not (os.path.exists(os.path.join(path, "done")) and os.path.exists(log)):
        return rows
    start = None
    done_at = {}
    with open(log) as f:
        for line in f:
            if start is None:
                start = stamp(line)
            if "event=round_done" in line:
                kv = pairs(line)
                done_at[int(kv["round"])] = (int(kv["dataset"]), stamp(line) - start)
    if os.path.exists(evals):
        with open(evals) as f:
            for line in f:
                try:
                    r = json.loads(line)
                except ValueError:
                    continue
                k = int(r.get("dagger_round", 0)) - 1
                if k < 0 or k not in done_at:
                    continue
                tuples, wall = done_at[k]
                rows[k] = {"tuples": tuples, "wall_s": wall, "goal_pct": r["goal_pct"],
                           "captured": r["captured"], "out_of_bounds": r["out_of_bounds"],
                           "out_of_time": r["out_of_time"], "trials": r["trials"]}
    return rows


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: dagger_table.py RUN_DIR")
    run = sys.argv[1]
    with open(os.path.join(run, "config.json")) as f:
        cfg = json.load(f)
    seeds = range(1, cfg["seeds"] + 1)
    arms = ["dagger", "bc"]
    data = {a: {s: load_arm(os.path.join(run, f"s{s}", a)) for s in seeds} for a in arms}
    teacher = {}
    for s in seeds:
        p = os.path.join(run, f"s{s}", "teacher.txt")
        if os.path.exists(p):
            with open(p) as f:
                teacher[s] = {k: float(v.rstrip("%")) for k, v in pairs(f.read()).items()
                              if re.match(r"^[0-9.]+%?$", v)}

    out = []
    out.append(f"# DAgger: {cfg['task']}, {cfg['teacher']} teacher, {cfg['network']} "
               f"{cfg['hidden']}\n")
    out.append(f"Seeds 1-{cfg['seeds']}; each snapshot scored on the same {cfg['eval_trials']} "
               f"held-out trials per seed (the teacher too). Round 0 is behaviour cloning on "
               f"{cfg['bc_tuples']} teacher tuples ({cfg['bc_epochs']} epochs); each later round "
               f"adds about {cfg['round_tuples']} tuples and trains {cfg['round_epochs']} epochs on "
               f"everything so far (the learning rate steps x0.1 every {cfg.get('lr_step_epochs', 5)} "
               f"epochs of a round, from the top each round). dagger: beta_i = {cfg['beta_p']}^i "
               f"({'per trial' if cfg['beta_per_trial'] else 'per step'}); bc: beta = 1 (the "
               f"teacher executes every step). Goal % is the mean ± the 95% Student-t half-width "
               f"over seeds; outcome counts are means per {cfg['eval_trials']} trials. "
               f"CPU: {cfg.get('cpu', '?')}.\n")
    tg = [teacher[s]["goal_pct"] for s in seeds if s in teacher]
    if tg:
        cnt = lambda key: cell([teacher[s][key] for s in seeds if s in teacher], 1)
        out.append(f"Teacher on the same trials: goal {cell(tg)}%, captured {cnt('captured')}, "
                   f"out of bounds {cnt('out_of_bounds')}, out of time {cnt('out_of_time')}.\n")
    out.append("| round | tuples | DAgger goal % | captured | out of bounds | out of time | wall s "
               "| BC (same tuples) goal % | captured | out of bounds | out of time | BC tuples "
               "| DAgger / teacher |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    rows_csv = []
    for k in range(cfg["rounds"] + 1):
        d = [data["dagger"][s][k] for s in seeds if k in data["dagger"][s]]
        b = [data["bc"][s][k] for s in seeds if k in data["bc"][s]]
        if not d and not b:
            continue
        ratio = "-"
        paired = [data["dagger"][s][k]["goal_pct"] / teacher[s]["goal_pct"] * 100 for s in seeds
                  if k in data["dagger"][s] and s in teacher and teacher[s]["goal_pct"] > 0]
        if paired:
            ratio = cell(paired) + "%"
        out.append(
            f"| {k} | {cell([r['tuples'] for r in d], 0)} | {cell([r['goal_pct'] for r in d])} "
            f"| {cell([r['captured'] for r in d])} | {cell([r['out_of_bounds'] for r in d])} "
            f"| {cell([r['out_of_time'] for r in d])} | {cell([r['wall_s'] for r in d], 0)} "
            f"| {cell([r['goal_pct'] for r in b])} | {cell([r['captured'] for r in b])} "
            f"| {cell([r['out_of_bounds'] for r in b])} | {cell([r['out_of_time'] for r in b])} "
            f"| {cell([r['tuples'] for r in b], 0)} | {ratio} |")
        for arm in arms:
            for s in seeds:
                r = data[arm][s].get(k)
                if r:
                    rows_csv.append({"arm": arm, "seed": s, "round": k, **r})
    # The final snapshots with the teacher's kick parameters (dagger.sh writes them for the
    # stochastic teacher).
    oracle = {}
    for arm in arms:
        for s in seeds:
            p = os.path.join(run, f"s{s}", arm, "kick_oracle.txt")
            if os.path.exists(p):
                with open(p) as f:
                    v = pairs(f.read()).get("goal_pct")
                if v is not None:
                    oracle.setdefault(arm, []).append(float(v))
    if oracle:
        out.append("")
        out.append("Final snapshot with the teacher's kick parameters (`kick-oracle:PATH`: the "
                   "mimic chooses every action, the teacher's kick power and direction are played "
                   "when both kick; docs/RESULTS.md): "
                   + ", ".join(f"{a} {cell(v)}%" for a, v in oracle.items())
                   + (f"; teacher {cell(tg)}%." if tg else "."))
    out.append("")
    with open(os.path.join(run, "table.md"), "w") as f:
        f.write("\n".join(out) + "\n")
    with open(os.path.join(run, "table.csv"), "w", newline="") as f:
        fields = ["arm", "seed", "round", "tuples", "wall_s", "goal_pct", "captured",
                  "out_of_bounds", "out_of_time", "trials"]
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows_csv)
    print("\n".join(out))


if __name__ == "__main__":
    main()
