#!/usr/bin/env bash
# deploy/shots.py over the game logs of a short evaluation against the keeper: its outcome counts
# are the evaluator's own, the out-of-bounds split adds up to the out-of-bounds count, the
# agent's last kicks are found, and a folder without game logs is refused by name.
#
# Usage: tests/deploy/shots_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
build="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

line=$("$build/evaluator/mimic-evaluator" --once --policy stochastic --task keeper --trials 60 \
  --seed 3 --record-games "$work/rec" 2>/dev/null) || fail "mimic-evaluator --once failed"
field() { sed -nE "s/.*(^| )$1=([^ ]+).*/\\2/p" <<<"$line"; }
table=$(python3 deploy/shots.py "$work/rec") || fail "shots.py failed"
row=$(tail -1 <<<"$table")
IFS='|' read -r _ _ trials goals captured oob oot goal_line side half keeper _ _ inside _ <<<"${row// /}"
[[ "$trials" == 60 ]] || fail "trials $trials, not 60: $table"
goal_pct=$(field goal_pct)
[[ "$(awk -v p="$goal_pct" 'BEGIN { printf "%d", p * 60 / 100 + 0.5 }')" == "$goals" ]] ||
  fail "goals $goals against the evaluator's goal_pct=$goal_pct"
[[ "$captured" == "$(field captured)" ]] || fail "captured $captured against $(field captured)"
[[ "$oob" == "$(field out_of_bounds)" ]] || fail "out of bounds $oob against $(field out_of_bounds)"
[[ "$oot" == "$(field out_of_time)" ]] || fail "out of time $oot against $(field out_of_time)"
(( oob > 0 )) || fail "no out-of-bounds trial to split in 60 (seed 3): $table"
(( goal_line + side + half == oob )) || fail "the exits $goal_line + $side + $half are not $oob"
(( keeper <= oob )) || fail "more keeper touches than out-of-bounds trials: $table"
aimed=${inside#*/}
(( aimed >= 1 && aimed <= oob )) || fail "agent kicks toward the goal in $aimed of $oob out-of-bounds trials"

mkdir "$work/empty"
if python3 deploy/shots.py "$work/empty" 2>"$work/err"; then fail "an empty folder was accepted"; fi
grep -q "empty: no trial-\*.rcg game logs" "$work/err" || fail "the refusal names no folder: $(cat "$work/err")"
echo "shots.py: $row"
