#!/usr/bin/env python3
"""How a policy's trials end, from their game logs: shots.py DIR...

DIR holds the .rcg game logs `mimic-evaluator --once ... --record-games DIR` writes, one per
trial, named trial-NNNNNN-OUTCOME.rcg. Per folder, one Markdown row: the outcome counts, then the
out-of-bounds trials split by where the ball left the half (over the goal line, a sideline or
back over the halfway line) and by who touched it last (the agent, the keeper), and the agent's last kick in them: its median
distance from the goal centre, the median distance from the centre at which its straight line
meets the goal line, and how many of those lines pass inside the posts. A touch is a frame where
the ball's speed rose by more than 0.3 m/cycle, given to the nearer of the agent (l 1) and the
keeper (r 1) when within 2 m, else to nobody. Standard library only.
"""
import math
import os
import re
import statistics
import sys

GOAL_LINE_X = 52.5
GOAL_HALF_WIDTH = 7.01  # SPEC.md: goal_width 14.02
SIDELINE_Y = 34.0
TOUCH_SPEED_RISE = 0.3
TOUCH_REACH = 2.0

NAME = re.compile(r"^trial-\d+-(goal|captured|out_of_bounds|out_of_time)\.rcg$")
NUMBER = r"(-?[\d.]+(?:e-?\d+)?)"
BALL = re.compile(r"\(\(b\) " + r" ".join([NUMBER] * 4) + r"\)")
AGENT = re.compile(r"\(\(l 1\) \S+ \S+ " + NUMBER + " " + NUMBER)
KEEPER = re.compile(r"\(\(r 1\) \S+ \S+ " + NUMBER + " " + NUMBER)


def frames(path):
    """[(ball x, y, vx, vy, agent (x, y), keeper (x, y) or None)] of a game log's show lines."""
    out = []
    with open(path) as f:
        for line in f:
            if not line.startswith("(show "):
                continue
            b, a, k = BALL.search(line), AGENT.search(line), KEEPER.search(line)
            if not (b and a):
                raise ValueError(f"{path}: a show line without the ball or player (l 1)")
            keeper = (float(k.group(1)), float(k.group(2))) if k else None
            out.append((*map(float, b.groups()), (float(a.group(1)), float(a.group(2))), keeper))
    return out


def last_touches(fr):
    """(the last toucher, the last frame index the agent kicked at or None)."""
    toucher, agent_kick = None, None
    for i in range(1, len(fr)):
        before, now = fr[i - 1], fr[i]
        if math.hypot(now[2], now[3]) - math.hypot(before[2], before[3]) <= TOUCH_SPEED_RISE:
            continue
        reach = {"agent": math.dist(before[4], before[:2])}
        if before[5] is not None:
            reach["keeper"] = math.dist(before[5], before[:2])
        who = min(reach, key=reach.get)
        toucher = who if reach[who] <= TOUCH_REACH else None
        if toucher == "agent":
            agent_kick = i
    return toucher, agent_kick


def folder_row(folder):
    names = sorted(n for n in os.listdir(folder) if NAME.match(n))
    if not names:
        raise ValueError(f"{folder}: no trial-*.rcg game logs (mimic-evaluator --record-games)")
    counts = {k: 0 for k in ("goal", "captured", "out_of_bounds", "out_of_time")}
    exits = {"goal line": 0, "sideline": 0, "halfway line": 0}
    keeper_last, distances, aims = 0, [], []
    for name in names:
        outcome = NAME.match(name).group(1)
        counts[outcome] += 1
        if outcome != "out_of_bounds":
            continue
        fr = frames(os.path.join(folder, name))
        bx, by = fr[-1][0], fr[-1][1]
        # HFO's offense half: out over the goal line, a sideline, or back over the halfway line.
        exits["goal line" if bx >= GOAL_LINE_X else "sideline" if abs(by) >= SIDELINE_Y
              else "halfway line"] += 1
        toucher, kick = last_touches(fr)
        keeper_last += toucher == "keeper"
        if kick is not None:
            (ax, ay), (x, y, vx, vy) = fr[kick - 1][4], fr[kick][:4]
            distances.append(math.hypot(GOAL_LINE_X - ax, ay))
            if vx > 0:
                aims.append(abs(y + (GOAL_LINE_X - x) * vy / vx))
    inside = sum(1 for a in aims if a <= GOAL_HALF_WIDTH)
    median = lambda v: f"{statistics.median(v):.1f}" if v else "-"
    return [os.path.basename(os.path.normpath(folder)), len(names), counts["goal"],
            counts["captured"], counts["out_of_bounds"], counts["out_of_time"],
            exits["goal line"], exits["sideline"], exits["halfway line"], keeper_last, median(distances), median(aims),
            f"{inside}/{len(aims)}"]


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if argv else 2
    header = ["folder", "trials", "goals", "captured", "out of bounds", "out of time",
              "OOB over the goal line", "OOB over a sideline", "OOB over the halfway line",
              "OOB last touched by the keeper",
              "agent's last kick: median distance to goal (m)",
              "median aim off centre at the goal line (m)", "aimed inside the posts"]
    rows = []
    for folder in argv:
        try:
            rows.append(folder_row(folder))
        except (OSError, ValueError) as e:
            print(f"shots.py: {e}", file=sys.stderr)
            return 1
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(str(v) for v in r) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
