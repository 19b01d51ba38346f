#!/usr/bin/env python3
"""Tables 1-3 and Figure 5 of a deploy/reproduce.sh run folder, beside the paper's figures.

Reads RUN/rows/*/row.json (one per trained row and seed, written by deploy/run-local.sh),
RUN/teachers/*.txt (the teachers alone, mimic-evaluator --once lines) and RUN/panels/*.svg, and
writes RUN/tables.md, RUN/table1.csv, RUN/table2.csv, RUN/table3.csv and one
RUN/figure5-<protocol>.svg per protocol. Every learned figure is the mean over seeds with a 95%
Student-t interval (mean +- half-width); the teacher's figure on the same trials is in
parentheses, as in the paper.

Usage: deploy/reproduce_tables.py RUN_DIR
"""
import csv
import glob
import json
import math
import os
import re
import sys

# Columns of Tables 1 and 2: (key, header, decimals).
METRICS = [
    ("softmax", "Softmax loss", 4), ("euclidean", "Euclidean loss", 2),
    ("dash_acc", "Dash acc", 2), ("turn_acc", "Turn acc", 2), ("kick_acc", "Kick acc", 2),
    ("dash_power", "Dash power", 4), ("dash_angle", "Dash angle", 4),
    ("turn_angle", "Turn angle", 3), ("kick_power", "Kick power", 3),
    ("kick_angle", "Kick angle", 3), ("score", "Score %", 1), ("steps", "Avg trial time", 1),
]
KEYS = [m[0] for m in METRICS]

# The paper's Table 1 (hidden sizes -> METRICS in order) and Table 2 (plus the teacher's score
# and trial time), from ../shared/seed.
PAPER_T1 = {
    "256": (0.1753, 62.87, 99.13, 60.59, 97.23, 0.4475, 0.8364, 16.29, 8.714, 5.026, 28.1, 147.2),
    "256,32": (0.1434, 50.06, 99.28, 61.73, 97.47, 0.5586, 0.6943, 13.59, 8.680, 4.668, 37.5, 120.3),
    "256,100,32": (0.1452, 43.50, 99.26, 65.54, 97.56, 0.5346, 0.5446, 10.04, 8.280, 4.659, 81.3, 90.09),
    "500,256,100,32": (0.1407, 40.65, 99.19, 71.08, 97.88, 0.5028, 0.6710, 7.745, 8.111, 4.308, 93.8, 78.89),
    "1000,512,200,64": (0.1366, 42.52, 99.39, 72.16, 98.28, 0.6150, 0.6702, 7.163, 8.072, 4.339, 96.9, 76.54),
}
PAPER_T2 = {
    ("UNI", "DET", "N"): ((0.0331, 11.69, 99.44, 91.50, 99.94, 0.1282, 0.2374, 1.645, 0.7089, 2.4378, 97, 72.78), (99.8, 72.67)),
    ("UNI", "STO", "N"): ((0.1366, 42.52, 99.39, 72.16, 98.28, 0.6150, 0.6702, 7.163, 8.072, 4.339, 92.4, 76.54), (96.4, 72.84)),
    ("UNI", "STO", "Y"): ((0.1993, 197.2, 98.78, 59.64, 98.27, 1.356, 0.6923, 14.21, 14.30, 33.39, 4, 97.78), (71.5, 80.92)),
    ("SEP", "STO", "Y"): ((0.098, 175.26, 99.37, 78.01, 99.23, 1.237, 0.771, 8.48, 13.18, 32.45, 12, 84), (71.5, 80.92)),
}
T2_ROWS = [("UNI", "DET", "N"), ("UNI", "STO", "N"), ("UNI", "STO", "Y"), ("SEP", "STO", "Y"),
           ("SEP", "DET", "N"), ("SEP", "STO", "N")]
MAIN_NET = "1000,512,200,64"
# Table 3: 200 trials per policy against the keeper: GOAL, CAP, OOB, OOT.
PAPER_T3 = [("Stochastic teacher", (143, 34, 20, 3)), ("Deterministic teacher", (7, 193, 0, 0)),
            ("Unified mimic", (8, 138, 49, 5)), ("Separated mimic", (24, 123, 44, 9))]
OUTCOMES = [("goal", "GOAL"), ("captured", "CAP"), ("out_of_bounds", "OOB"), ("out_of_time", "OOT")]

PROTOCOLS = {
    "paper": "the paper's protocol: raw weights, fixed learning rate, minibatches in file order, "
             "the last 10% of the file held out, the last epoch's network scored",
    "mimic": "mimic's defaults: weight average, learning rate x0.1 every 5 epochs, shuffled "
             "minibatches, blocks held out across the file, the best snapshot (as the evaluator "
             "daemon scored it) scored again on other trials",
}

# Two-sided 95% Student-t quantiles by degrees of freedom.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
       9: 2.262, 10: 2.228, 15: 2.131, 20: 2.086, 30: 2.042}


def t95(df):
    for d in sorted(T95):
        if df <= d:
            return T95[d]
    return 1.96


def mean_ci(values):
    """(mean, half-width of the 95% interval or None for one value, n)."""
    n = len(values)
    if n == 0:
        return None, None, 0
    m = sum(values) / n
    if n == 1:
        return m, None, 1
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, t95(n - 1) * sd / math.sqrt(n), n


def fmt(value, decimals):
    return "-" if value is None else f"{value:.{decimals}f}"


def cell(values, decimals):
    m, hw, n = mean_ci(values)
    if n == 0:
        return "-"
    return fmt(m, decimals) if hw is None else f"{fmt(m, decimals)} ± {fmt(hw, decimals)}"


def figures(row):
    """A row.json as the METRICS values."""
    h = row["heldout"]
    acc, dev = h["action_accuracy"], h["param_deviation"]
    return {
        "softmax": h["softmax_loss"], "euclidean": h["euclidean_loss"],
        "dash_acc": 100 * acc[0], "turn_acc": 100 * acc[1], "kick_acc": 100 * acc[3],
        "dash_power": dev[0], "dash_angle": dev[1], "turn_angle": dev[2],
        "kick_power": dev[4], "kick_angle": dev[5],
        "score": row["scored"]["goal_pct"], "steps": row["scored"]["mean_steps"],
        "teacher_score": row["teacher_eval"]["goal_pct"],
        "teacher_steps": row["teacher_eval"]["mean_steps"],
    }


def parse_line(text):
    return {k: float(v) for k, v in re.findall(r"([a-z_]+)=([0-9.]+)", text)}


def load(run):
    rows = {}  # (protocol, arch, teacher, goalie, hidden) -> [row.json]
    bad = []
    for path in sorted(glob.glob(os.path.join(run, "rows", "*", "row.json"))):
        try:
            with open(path) as f:
                r = json.load(f)
            key = (r["protocol"], r["arch"], "STO" if r["teacher"] in ("STO", "HEL") else r["teacher"],
                   r["goalie"], r["hidden"])
            r["figures"] = figures(r)
            rows.setdefault(key, []).append(r)
        except (OSError, ValueError, KeyError, TypeError, IndexError) as e:
            bad.append(f"{path}: {e}")
    teachers = {}  # (task, teacher) -> [outcome dicts]
    for path in sorted(glob.glob(os.path.join(run, "teachers", "*-s*.txt"))):
        m = re.match(r"(empty-goal|keeper)-(\w+)-s(\d+)\.txt$", os.path.basename(path))
        if not m:
            continue
        with open(path) as f:
            line = parse_line(f.read())
        if "trials" in line:
            teachers.setdefault((m.group(1), m.group(2)), []).append(line)
    return rows, teachers, bad


def seeds_note(rs):
    return f"{len(rs)} seed{'s' if len(rs) != 1 else ''}" if rs else "not run"


def metric_cells(rs, teacher=True):
    cells = []
    for key, _, dec in METRICS:
        c = cell([r["figures"][key] for r in rs], dec)
        if teacher and key in ("score", "steps") and rs:
            t = mean_ci([r["figures"]["teacher_" + key] for r in rs])[0]
            c += f" ({fmt(t, dec)})"
        cells.append(c)
    return cells


def csv_fields(rs):
    out = {}
    for key in KEYS + ["teacher_score", "teacher_steps"]:
        m, hw, n = mean_ci([r["figures"][key] for r in rs])
        out[key + "_mean"] = "" if m is None else f"{m:.6g}"
        out[key + "_ci95"] = "" if hw is None else f"{hw:.6g}"
    return out


class CsvTable:
    """A CSV file whose header is the first record's keys."""

    def __init__(self, f):
        self.f, self.writer = f, None

    def add(self, rec):
        if self.writer is None:
            self.writer = csv.DictWriter(self.f, fieldnames=list(rec))
            self.writer.writeheader()
        self.writer.writerow(rec)


def table_header(first):
    cols = first + [h for _, h, _ in METRICS]
    return ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]


def write_tables(run, cfg, rows, teachers, bad):
    protocols = [p for p in ("paper", "mimic") if p in cfg["protocols"].split(",")]
    tables = cfg["tables"].split(",")
    md = [f"# Reproducing the paper's tables: run {os.path.basename(run)}", ""]
    md.append(f"Commit {cfg.get('commit', '?')}; {cfg['seeds']} seeds; {cfg['trials']} trials per "
              f"dataset (one actor); {cfg['paper_epochs']} epochs (paper protocol), "
              f"{cfg['mimic_epochs']} (mimic protocol); scores over {cfg['final_trials']} trials "
              f"per row and seed. STO is the `{cfg['sto_teacher']}` teacher."
              + (" **A --quick run: its figures say that the pipeline works, not what mimic "
                 "reaches.**" if cfg.get("quick") else ""))
    md.append("")
    md.append("Learned figures: mean over seeds ± the half-width of the 95% Student-t interval "
              "(one seed: the value alone). Losses, accuracies (%) and deviations are the "
              "held-out split's at the last epoch, of the raw weights; score and trial time are "
              "the scored network's, the teacher's on the same trials in parentheses.")
    md.append("")
    for p in protocols:
        md.append(f"- **{p}**: {PROTOCOLS[p]}.")
    md.append("")
    if bad:
        md += ["Unreadable rows (left out): " + "; ".join(bad), ""]

    with open(os.path.join(run, "table1.csv"), "w", newline="") as f1, \
         open(os.path.join(run, "table2.csv"), "w", newline="") as f2, \
         open(os.path.join(run, "table3.csv"), "w", newline="") as f3:
        w1, w2, w3 = CsvTable(f1), CsvTable(f2), CsvTable(f3)
        if "1" in tables:
            md.append("## Table 1: depth and width (unified network, STO teacher, empty goal)")
            for p in protocols:
                md += ["", f"Protocol **{p}**.", ""] + table_header(["Network", "Source"])
                for hidden, paper in PAPER_T1.items():
                    rs = rows.get((p, "UNI", "STO", "N", hidden), [])
                    md.append(f"| {hidden.replace(',', '-')} | paper | "
                              + " | ".join(fmt(v, d) for v, (_, _, d) in zip(paper, METRICS)) + " |")
                    md.append(f"| | mimic, {seeds_note(rs)} | " + " | ".join(metric_cells(rs)) + " |")
                    rec = {"protocol": p, "network": hidden, "seeds": len(rs), **csv_fields(rs),
                           **{"paper_" + k: v for k, v in zip(KEYS, paper)}}
                    w1.add(rec)
            md.append("")
        if "2" in tables:
            md.append("## Table 2: teacher, task and network (1000-512-200-64)")
            for p in protocols:
                md += ["", f"Protocol **{p}**.", ""] + table_header(["Arch", "Teacher", "Goalie", "Source"])
                for key in T2_ROWS:
                    rs = rows.get((p,) + key + (MAIN_NET,), [])
                    arch, teach, goalie = key
                    paper = PAPER_T2.get(key)
                    if paper:
                        vals = [fmt(v, d) for v, (_, _, d) in zip(paper[0], METRICS)]
                        vals[-2] += f" ({fmt(paper[1][0], 1)})"
                        vals[-1] += f" ({fmt(paper[1][1], 2)})"
                        md.append(f"| {arch} | {teach} | {goalie} | paper | " + " | ".join(vals) + " |")
                    else:
                        md.append(f"| {arch} | {teach} | {goalie} | paper | not reported" + " |" * len(METRICS))
                    md.append(f"| | | | mimic, {seeds_note(rs)} | " + " | ".join(metric_cells(rs)) + " |")
                    rec = {"protocol": p, "arch": arch, "teacher": teach, "goalie": goalie,
                           "seeds": len(rs), **csv_fields(rs),
                           **{"paper_" + k: (v if paper else "") for k, v in
                              zip(KEYS, paper[0] if paper else [None] * len(KEYS))},
                           "paper_teacher_score": paper[1][0] if paper else "",
                           "paper_teacher_steps": paper[1][1] if paper else ""}
                    w2.add(rec)
            md.append("")
        if "3" in tables:
            sto = cfg["sto_teacher"]
            md.append("## Table 3: scoring on the keeper, outcomes per 200 trials")
            md.append("")
            md.append(f"Counts are per 200 trials (each seed's {cfg['final_trials']} scaled to 200), "
                      "mean ± 95% half-width over seeds; the teachers play the same trials as the "
                      "mimics and do not depend on the protocol.")
            for p in protocols:
                md += ["", f"Protocol **{p}**.", "", "| Policy | Source | GOAL | CAP | OOB | OOT |",
                       "|---|---|---|---|---|---|"]
                sources = {
                    "Stochastic teacher": [t for t in teachers.get(("keeper", sto), [])],
                    "Deterministic teacher": [t for t in teachers.get(("keeper", "deterministic"), [])],
                    "Unified mimic": [r["scored"] for r in rows.get((p, "UNI", "STO", "Y", MAIN_NET), [])],
                    "Separated mimic": [r["scored"] for r in rows.get((p, "SEP", "STO", "Y", MAIN_NET), [])],
                }
                for name, paper in PAPER_T3:
                    ls = sources[name]
                    md.append(f"| {name} | paper | " + " | ".join(str(v) for v in paper) + " |")
                    cells, rec = [], {"protocol": p, "policy": name, "seeds": len(ls)}
                    for (k, _), pv in zip(OUTCOMES, paper):
                        per200 = [200.0 * l[k if k != "goal" else "goal_pct"] / (100.0 if k == "goal" else l["trials"])
                                  for l in ls]
                        cells.append(cell(per200, 1))
                        m, hw, _ = mean_ci(per200)
                        rec[k + "_per200_mean"] = "" if m is None else f"{m:.4g}"
                        rec[k + "_per200_ci95"] = "" if hw is None else f"{hw:.4g}"
                        rec["paper_" + k] = pv
                    md.append(f"| | mimic, {seeds_note(ls)} | " + " | ".join(cells) + " |")
                    w3.add(rec)
            md.append("")
    md.append("## Figure 5")
    md.append("")
    for p in protocols:
        md.append(f"- `figure5-{p}.svg`: (a)-(d) the unified mimic with 1 to 4 hidden layers on the "
                  "empty goal; (e) the STO teacher against the keeper; (f) the unified and (g) the "
                  "separated mimic against the keeper; (h) the deterministic teacher against the "
                  "keeper. Seed 1, the same three trials in every panel of a row.")
    md.append("")
    with open(os.path.join(run, "tables.md"), "w") as f:
        f.write("\n".join(md))


def panel(path, x, y, w, h, label, ident):
    """An SVG panel nested at (x, y) scaled to w x h, under a label; a grey box when missing."""
    out = [f'<text x="{x + 4}" y="{y + 16}" font-size="15" font-weight="bold">{label}</text>']
    y += 22
    if not os.path.exists(path):
        out.append(f'<rect x="{x}" y="{y}" width="{w}" height="{h}" fill="#eee" stroke="#999"/>')
        out.append(f'<text x="{x + w / 2}" y="{y + h / 2}" text-anchor="middle" fill="#666">not run</text>')
        return out
    with open(path) as f:
        svg = f.read()
    svg = re.sub(r"<\?xml[^>]*\?>\s*", "", svg)
    root = re.search(r"<svg\b[^>]*>", svg)
    width = float(re.search(r'width="([0-9.]+)"', root.group(0)).group(1))
    height = float(re.search(r'height="([0-9.]+)"', root.group(0)).group(1))
    for old in set(re.findall(r'id="([^"]+)"', svg)):  # ids unique across panels
        svg = svg.replace(f'id="{old}"', f'id="{old}-{ident}"').replace(f"url(#{old})", f"url(#{old}-{ident})")
    svg = svg[:root.start()] + (f'<svg x="{x}" y="{y}" width="{w}" height="{h}" '
                                f'viewBox="0 0 {width:g} {height:g}" font-family="sans-serif" '
                                f'font-size="12">') + svg[root.end():]
    out.append(svg)
    return out


def write_figure(run, protocol):
    p = os.path.join(run, "panels")
    row = lambda name: os.path.join(p, f"{protocol}-{name}-s1.svg")
    sto = json.load(open(os.path.join(run, "config.json")))["sto_teacher"]
    panels = [
        ("(a) 1 hidden layer: 256", row("UNI-STO-N-256")),
        ("(b) 2 layers: 256-32", row("UNI-STO-N-256-32")),
        ("(c) 3 layers: 256-100-32", row("UNI-STO-N-256-100-32")),
        ("(d) 4 layers: 1000-512-200-64", row("UNI-STO-N-1000-512-200-64")),
        (f"(e) {sto} teacher vs keeper", os.path.join(p, f"teacher-keeper-{sto}.svg")),
        ("(f) unified mimic vs keeper", row("UNI-STO-Y-1000-512-200-64")),
        ("(g) separated mimic vs keeper", row("SEP-STO-Y-1000-512-200-64")),
        ("(h) deterministic teacher vs keeper", os.path.join(p, "teacher-keeper-deterministic.svg")),
    ]
    w, h, gap = 432, 385, 16
    width, height = 4 * w + 5 * gap, 2 * (h + 22) + 3 * gap + 30
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{gap}" y="22" font-size="17" font-weight="bold">Figure 5, protocol {protocol}: '
           f'the first row on the empty goal, the second against the keeper</text>']
    for i, (label, path) in enumerate(panels):
        x = gap + (i % 4) * (w + gap)
        y = 30 + gap + (i // 4) * (h + 22 + gap)
        out += panel(path, x, y, w, h, label, f"p{i}")
    out.append("</svg>\n")
    with open(os.path.join(run, f"figure5-{protocol}.svg"), "w") as f:
        f.write("\n".join(out))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: reproduce_tables.py RUN_DIR")
    run = sys.argv[1]
    try:
        with open(os.path.join(run, "config.json")) as f:
            cfg = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"reproduce_tables: {run}/config.json: {e}")
    rows, teachers, bad = load(run)
    write_tables(run, cfg, rows, teachers, bad)
    for p in cfg["protocols"].split(","):
        write_figure(run, p)
    print(f"reproduce_tables: {sum(len(v) for v in rows.values())} rows, "
          f"{sum(len(v) for v in teachers.values())} teacher evaluations -> {run}/tables.md")


if __name__ == "__main__":
    main()
