#!/usr/bin/env bash
# deploy/run-local.sh end to end on a tiny run (1 actor, 40 trials, a small network, one epoch):
# it must finish, write a summary with the Table 2 row, and keep the snapshots it scored. Then the
# same run folder with another network: the learner refuses the old checkpoint, and run-local must
# fail without a summary (it used to score the old run's snapshots as if they were the new run's).
#
# Usage: tests/deploy/run_local_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
source "$(dirname "$0")/ports.sh"
build="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; for f in "$work"/*.log; do echo "--- $f" >&2; tail -n 20 "$f" >&2; done; exit 1; }

# Three consecutive free ports (learner ingest, snapshots, reports).
port=$(free_ports 3)
[[ -n "$port" ]] || fail "no free ports"

run=(deploy/run-local.sh --no-build --build-dir "$build" --actors 1 --trials 40 --epochs 1
     --eval-trials 5 --final-trials 10 --base-port "$port" --timeout-min 4 --run-dir "$work/run")

"${run[@]}" --hidden 32,16 >"$work/first.log" 2>&1 || fail "the tiny run exited with $?"
summary="$work/run/summary.md"
[[ -f "$summary" ]] || fail "no summary.md"
grep -q '^| UNI | STO | N | ' "$summary" || fail "summary.md has no Table 2 row"
for f in best-snapshot.pb final-snapshot.pb final-eval.txt learner/train.jsonl; do
  [[ -s "$work/run/$f" ]] || fail "the run left no $f"
done
grep -q '^teacher: .*goal_pct=' "$work/run/final-eval.txt" || fail "final-eval.txt has no teacher line"

rm "$summary" "$work/run/final-eval.txt"
if "${run[@]}" --hidden 16 >"$work/second.log" 2>&1; then
  fail "a run over a folder left by another network exited 0"
fi
grep -q 'the learner failed' "$work/second.log" || fail "run-local did not say the learner failed"
[[ ! -e "$summary" && ! -e "$work/run/final-eval.txt" ]] || fail "a failed run wrote a summary"
echo "PASS"
