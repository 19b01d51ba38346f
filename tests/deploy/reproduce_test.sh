#!/usr/bin/env bash
# deploy/reproduce.sh --quick end to end with the binaries of this build: every row of Tables 1-3
# trained and scored for both protocols and both seeds through the real daemons, the tables as
# Markdown and CSV with an interval for every learned figure, Figure 5 as SVG; a second run over
# the same folder trains nothing again; bad flags are refused by name.
#
# Usage: tests/deploy/reproduce_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
source "$(dirname "$0")/ports.sh"
build="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log "$work"/run/reproduce.log; do [[ -f "$f" ]] && { echo "--- $f" >&2; tail -n 30 "$f" >&2; }; done
  exit 1
}

# Bad flags: refused by name, nothing run.
refuses_bad_flags "$work" deploy/reproduce.sh --no-build --build-dir "$build" -- \
  "--protocols paper,best" "--tables 4" "--seeds two" "--sto-teacher helio" "--frobnicate"

# Two jobs of three free ports each.
port=$(free_ports 6)
[[ -n "$port" ]] || fail "no free ports"

run=(deploy/reproduce.sh --quick --no-build --build-dir "$build" --base-port "$port" --run-dir "$work/run")
"${run[@]}" >"$work/first.log" 2>&1 || fail "reproduce.sh --quick exited with $?"
out="$work/run"
for f in tables.md table1.csv table2.csv table3.csv figure5-paper.svg figure5-mimic.svg curves.md curves.svg config.json; do
  [[ -s "$out/$f" ]] || fail "the run left no $f"
done
# 2 protocols x 2 seeds x 10 networks/tasks/teachers.
n=$(ls "$out"/rows/*/row.json | wc -l)
(( n == 40 )) || fail "$n row.json files, expected 40"
# Every learned row of every table ran on both seeds, and its figures carry an interval.
if grep -E '^\| .*\| mimic, ' "$out/tables.md" | grep -v 'mimic, 2 seeds' >&2; then
  fail "a row of tables.md did not run on 2 seeds"
fi
rows=$(grep -cE '^\| .*\| mimic, 2 seeds \|' "$out/tables.md")
# Table 1: 5 networks, Table 2: 6 rows, Table 3: 4 policies; each for 2 protocols.
(( rows == 30 )) || fail "tables.md has $rows learned rows, expected 30"
grep -E '^\| 1000-512-200-64 \| paper \| 0.1366 ' "$out/tables.md" >/dev/null || fail "Table 1 lacks the paper's figures"
grep -E '^\| \| mimic, 2 seeds \| [0-9.]+ ± [0-9.]+ \|' "$out/tables.md" >/dev/null || fail "no interval in Table 1"
grep -q 'SEP | DET | N | paper | not reported' "$out/tables.md" || fail "Table 2 lacks the rows the paper left out"
# CSV: a header and one line per row and protocol.
[[ $(wc -l <"$out/table1.csv") -eq 11 ]] || fail "table1.csv: $(wc -l <"$out/table1.csv") lines"
[[ $(wc -l <"$out/table2.csv") -eq 13 ]] || fail "table2.csv: $(wc -l <"$out/table2.csv") lines"
[[ $(wc -l <"$out/table3.csv") -eq 9 ]] || fail "table3.csv: $(wc -l <"$out/table3.csv") lines"
# A learned row's score is the scored snapshot's, and the teacher's is beside it.
jq -e '.scored.trials == 40 and .teacher_eval.trials == 40 and (.heldout.samples > 0)' \
  "$out/rows/paper-UNI-STO-Y-1000-512-200-64-s2/row.json" >/dev/null || fail "row.json lacks its evaluations"
jq -e '.protocol == "paper" and .scored_snapshot == "final"' \
  "$out/rows/paper-UNI-DET-N-1000-512-200-64-s1/row.json" >/dev/null || fail "the paper protocol did not score the final network"
jq -e '.protocol == "mimic" and .scored_snapshot == "best"' \
  "$out/rows/mimic-SEP-STO-N-1000-512-200-64-s2/row.json" >/dev/null || fail "the mimic protocol did not score the best snapshot"
grep -q 'epoch_order=file holdout_split=tail' "$out/rows/paper-UNI-STO-N-256-s1/learner.log" ||
  fail "the paper protocol's learner did not train in file order with the tail held out"
grep -q 'epoch_order=shuffled holdout_split=blocks' "$out/rows/mimic-UNI-STO-N-256-s1/learner.log" ||
  fail "the mimic protocol's learner did not shuffle"
grep -q 'event=loss .* directions=raw' "$out/rows/paper-UNI-STO-N-256-s1/learner.log" ||
  fail "the paper protocol's learner did not take the paper's raw direction errors"
grep -q 'event=loss .* directions=circular' "$out/rows/mimic-UNI-STO-N-256-s1/learner.log" ||
  fail "the mimic protocol's learner did not measure directions on the circle"
# Figure 5: well-formed SVG with all eight panels drawn (nothing "not run").
python3 - "$out" <<'EOF' || fail "figure5 SVGs are not well-formed or miss panels"
import sys, xml.etree.ElementTree as ET
for p in ("paper", "mimic"):
    text = open(f"{sys.argv[1]}/figure5-{p}.svg").read()
    root = ET.fromstring(text)
    nested = [e for e in root.iter() if e.tag.endswith("svg") and e is not root]
    assert len(nested) == 8, (p, len(nested))
    assert "not run" not in text, p
EOF

# The same folder again: everything is done, nothing is trained or collected again.
first=$(grep -c "reproduce: done " "$out/reproduce.log")
(( first == 46 )) || fail "$first jobs done, expected 46 (6 datasets, 40 rows)"
"${run[@]}" >"$work/second.log" 2>&1 || fail "the second run exited with $?"
again=$(grep -c "reproduce: done " "$out/reproduce.log")
(( again == first )) || fail "the second run trained or collected again ($first then $again jobs)"
echo "PASS"
