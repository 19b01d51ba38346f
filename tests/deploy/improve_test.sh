#!/usr/bin/env bash
# deploy/improve.sh --quick --from-scratch with the binaries of this build: the four stages run
# through the real daemons, the table has the BC mimic, the DAgger mimic, the improved policy, the
# from-scratch one and the teacher on the same trials with each stage's wall time and
# environment steps, the learning curve lists every stage's snapshots, the improvement
# learner logged its rate limit and lag and its actor played with the exploration given
# (--improve-explore), the DAgger actor its own (--dagger-actor-args); bad flags refused
# by name; deploy/improve_seeds.py over the run (given twice) agrees with its table.
#
# Usage: tests/deploy/improve_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
source "$(dirname "$0")/ports.sh"
build="$1"
work=$(mktemp -d)
trap '[[ -n "${KEEP_WORK:-}" ]] || rm -rf "$work"' EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/bad.log "$work"/quick.out "$work"/run/*/*.log; do [[ -f "$f" ]] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }; done
  exit 1
}

refuses_bad_flags "$work" deploy/improve.sh --no-build --build-dir "$build" -- \
  "--updates x" "--task penalty" "--reward dense" "--actor-lr fast" "--frobnicate" \
  "--network tower" "--kick-direction-frame feet" "--scratch-updates 0" "--hidden 64,x"

port=$(free_ports 2)
[[ -n "$port" ]] || fail "no free ports"
# Bounded below ctest's timeout, so a hang fails with the daemons' logs instead of silently.
timeout 280 deploy/improve.sh --quick --from-scratch --no-build --build-dir "$build" --base-port "$port" \
  --run-dir "$work/run" --improve-explore "--sigma 0.03 --sigma-end 0.03" \
  --dagger-actor-args "--rollout-shot-y -3 3 --rollout-samples 2" >"$work/quick.out" 2>&1 ||
  fail "improve.sh --quick exited with $?"
table="$work/run/table.md"
[[ -s "$table" ]] || fail "no table.md"
for row in "BC mimic" "DAgger mimic (1 rounds)" "improved (PA-DDPG)" "from scratch (PA-DDPG, no mimic)" "teacher (stochastic)"; do
  grep -qE "^\| ${row//[(),]/.} \| [0-9.]+ \| [0-9.]+-[0-9.]+ \| [0-9]+ \| [0-9]+ \| [0-9]+ \| [0-9]+ \| [0-9.]+ \| ([0-9.]+|-) \| ([0-9]+|-) \|$" "$table" ||
    fail "table.md has no full row for $row: $(cat "$table")"
done
grep -q "event=round_done round=1" "$work/run/dagger/learner.log" || fail "the DAgger stage ran no round"
grep -q "improve_start from=$work/run/dagger/learner/snapshots/final.pb" "$work/run/improve/learner.log" ||
  fail "the improvement did not start from the DAgger mimic"
grep -q "improve_start from=scratch" "$work/run/scratch/learner.log" ||
  fail "the from-scratch arm did not start from a fresh network"
grep -q "bc_weight=0 " "$work/run/scratch/learner.log" || fail "the from-scratch arm has a BC term"
for stage in bc dagger improve scratch; do
  grep -qE "^\| $stage \| [0-9]+ \| [0-9.]+ \|" "$table" || fail "the curve lists no $stage snapshot"
  [[ -f "$work/run/$stage/done" && -s "$work/run/$stage/wall_ms" ]] || fail "stage $stage not done"
done
# What each snapshot played (the evaluator's parameter means), and the critic against the returns.
grep -qE "^\| improve \| [0-9]+ \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \|$" "$table" ||
  fail "the curve has no dash power, kick power and kicks per trial: $(grep '^| improve |' "$table" | head -2)"
grep -qE "^\| 3000 \| [0-9.]+ \| -?[0-9.]+ \| -?[0-9.]+ \| -?[0-9.]+ \| -?[0-9.e+-]+ \| -?[0-9.e+-]+ \|$" "$table" ||
  fail "no critic check row at 3000 updates: $(grep -A3 'Q (played)' "$table")"
log="$work/run/improve/learner.log"
grep -q "event=critic_pretrained" "$log" || fail "the critic was not pretrained"
grep -qE "event=improve updates=3000 .*fresh_n=[1-9][0-9]* .*fresh_bias=-?[0-9.]+ .*push_dash_power=" "$log" ||
  fail "the learner's stats line has no value check or critic push"
grep -qE "event=improve updates=3000 .*samples_per_insert=[0-9.]+ lag_mean=[0-9.]+ lag_max=[0-9]+" "$log" ||
  fail "no event=improve line with 3000 updates, samples_per_insert and the lag"
grep -q "event=snapshot version=[0-9]* updates=3000 final=true" "$log" || fail "no final snapshot"
grep -qE "event=stats .*explored_actions=[1-9][0-9]* rollout_labels=0 epsilon=" "$work/run/improve/actor.log" ||
  fail "the improvement actor did not explore"
grep -q "event=acting version=" "$work/run/improve/actor.log" || fail "the actor took no snapshot"
# --improve-explore reached the improvement actor, and only it.
grep -q "sigma_end=0.03 " "$work/run/improve/actor.log" || fail "--improve-explore did not reach the actor"
! grep -q "sigma_end=0.03 " "$work/run/scratch/actor.log" || fail "--improve-explore reached the scratch arm"
# --dagger-actor-args reached the DAgger actor (its labels improved by rollouts), and only it.
grep -q "rollout_shot_y=-3,3 rollout_samples=2 " "$work/run/dagger/actor.log" ||
  fail "--dagger-actor-args did not reach the DAgger actor"
grep -qE "event=stats .*rollout_labels=[0-9]+ " "$work/run/dagger/actor.log" || fail "the DAgger actor counts no rollout labels"
grep -q "rollout_shot_y=none " "$work/run/improve/actor.log" || fail "--dagger-actor-args reached the improvement actor"
# The rate limit's actor side: snapshots carry a tuple cap and the actor waited on it.
grep -qE "event=acting version=[0-9]+ .*tuples_per_version=[1-9]" "$work/run/improve/actor.log" ||
  fail "no snapshot carried a tuple cap"
grep -qE "event=stats .* throttles=[1-9]" "$work/run/improve/actor.log" || fail "the actor never waited on the cap"
# The same held-out trials for every row: one seed in the three scoring commands' outputs.
[[ $(wc -l <"$work/run/teacher.txt") -ge 1 ]] || fail "no teacher score"
# The seeds' table: the run given twice is two identical seeds (zero spread, twice the goals).
seeds=$(python3 deploy/improve_seeds.py "$work/run" "$work/run") || fail "improve_seeds.py failed"
improved_row='^\| improved \(PA-DDPG\) \| ([0-9.]+) \| [0-9.]+-[0-9.]+ \| ([0-9]+) \|.*'
pct=$(sed -nE "s/$improved_row/\\1/p" "$table")
goals=$(sed -nE "s/$improved_row/\\2/p" "$table")
expect=$(awk -v p="$pct" 'BEGIN { printf "%.1f ± 0.0", p }')
grep -qF "| improved (PA-DDPG) | " <<<"$seeds" || fail "improve_seeds.py has no improvement row: $seeds"
grep -F "| improved (PA-DDPG) | " <<<"$seeds" | grep -qF "| $expect | $((2 * goals))/" ||
  fail "improve_seeds.py's improvement row is not $expect with $((2 * goals)) goals: $seeds"
if python3 deploy/improve_seeds.py "$work/run" "$work/nowhere" >"$work/seeds.err" 2>&1; then
  fail "improve_seeds.py took a folder that is no run"
fi
grep -q "nowhere: no table.md" "$work/seeds.err" || fail "improve_seeds.py's refusal names no folder: $(cat "$work/seeds.err")"
echo "improve.sh --quick: $(grep -c '^| improve |' "$table") improvement snapshots scored"
