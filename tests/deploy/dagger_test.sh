#!/usr/bin/env bash
# DAgger through the real daemons with the binaries of this build:
#   1. deploy/dagger.sh --quick, one seed, both arms: every round's snapshot scored, the table
#      written with a row per round and the final snapshots' kick-oracle scores; bad flags
#      refused by name;
#   2. a learner and an actor killed (SIGKILL) mid-round and started again on the same folder and
#      actor id: the run goes on to its final snapshot, and every tuple the learner had
#      acknowledged before the kill is in its dataset after it.
#
# Usage: tests/deploy/dagger_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
source "$(dirname "$0")/ports.sh"
build="$1"
work=$(mktemp -d)
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log "$work"/*.out; do [[ -f "$f" ]] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }; done
  exit 1
}

# --- 1. bad flags, then the quick run (the kick-tower network with binned kick directions, so it
# goes through every daemon: trained, published, acted with by the actor's int8 path, scored).
refuses_bad_flags "$work" deploy/dagger.sh --no-build --build-dir "$build" -- \
  "--beta-p 1.5" "--arms dagger,rl" "--rounds x" "--task penalty" "--frobnicate" \
  "--param-loss-weights 1,1,1" "--directions wrapped" "--kick-direction-bins x" "--kick-power-bins 1.5" "--network towers" "--kick-direction-frame head"

port=$(free_ports 2)
[[ -n "$port" ]] || fail "no free ports"
deploy/dagger.sh --quick --seeds 1 --no-build --build-dir "$build" --base-port "$port" \
  --network kick-tower --kick-direction-bins 8 --kick-power-bins 5 --kick-direction-frame goal --run-dir "$work/run" >"$work/quick.out" 2>&1 ||
  fail "dagger.sh --quick exited with $?"
for f in table.md table.csv config.json s1/teacher.txt s1/dagger/done s1/bc/done; do
  [[ -s "$work/run/$f" || -f "$work/run/$f" ]] || fail "the run left no $f"
done
# Rounds 0, 1 and 2 in the table, with figures in both arms.
for k in 0 1 2; do
  grep -qE "^\| $k \| [0-9]" "$work/run/table.md" || fail "table.md has no row for round $k: $(cat "$work/run/table.md")"
done
# The dagger arm's actor played rounds 1 and 2 with the mimic; the bc arm's never executed it.
grep -q "event=mimic version=[0-9]* round=2 beta=0.2500" "$work/run/s1/dagger/actor.log" ||
  fail "the dagger actor did not take round 2's snapshot at beta 0.25"
grep -q "event=mimic .* round=1 beta=1.0000" "$work/run/s1/bc/actor.log" || fail "the bc actor did not play at beta 1"
grep -q "event=loss param_loss_weights=1,1,1,1,1,1 directions=circular kick_direction_bins=8 kick_power_bins=5 kick_direction_frame=goal" "$work/run/s1/dagger/learner.log" ||
  fail "the learner did not log its loss (circular directions by default, the 8 direction and 5 power bins and the goal frame asked for)"
grep -q '"kick_direction_bins": 8' "$work/run/config.json" || fail "config.json does not record the kick bins"
grep -q '"kick_power_bins": 5' "$work/run/config.json" || fail "config.json does not record the kick power bins"
grep -q '"kick_direction_frame": "goal"' "$work/run/config.json" || fail "config.json does not record the kick direction's frame"
grep -q "event=start .* network=kick-tower" "$work/run/s1/dagger/learner.log" || fail "the learner did not train the kick-tower network"
grep -qE "event=epoch .* train_samples_per_s=[0-9]+ threads=[0-9]+ train_share=[0-9.]+ team_wait_share=[0-9.]+ team_sleeps_per_step=[0-9.]+" \
  "$work/run/s1/dagger/learner.log" || fail "the learner's epoch lines lack the training rate and the threads' waits"
grep -qE "event=cpu .* team_spin_us=[0-9]+" "$work/run/s1/dagger/learner.log" || fail "the learner did not log its barrier spin"
# The evaluator scored one snapshot per round, marked with its round.
for r in 1 2 3; do
  grep -q "\"dagger_round\":$r" "$work/run/s1/dagger/evaluator/evaluations.jsonl" ||
    fail "no evaluation of round $r's snapshot"
done
# Each arm's final snapshot also played with the teacher's kick parameters, in the table.
for arm in dagger bc; do
  grep -q "goal_pct=" "$work/run/s1/$arm/kick_oracle.txt" || fail "no kick-oracle score for $arm"
done
grep -q "with the teacher's kick parameters" "$work/run/table.md" || fail "table.md has no kick-oracle line"
grep -q 'class="round"' "$work/run/s1/dagger/evaluator/learning_curve.svg" ||
  fail "the learning curve does not mark the rounds"
# A rerun over the same folder runs nothing again.
deploy/dagger.sh --quick --seeds 1 --no-build --build-dir "$build" --base-port "$port" \
  --network kick-tower --kick-direction-bins 8 --kick-power-bins 5 --kick-direction-frame goal --run-dir "$work/run" >"$work/again.out" 2>&1 ||
  fail "the rerun exited with $?"
[[ $(grep -c "done already" "$work/again.out") -eq 2 ]] || fail "the rerun trained again: $(cat "$work/again.out")"

# --- 2. kills mid-round.
port=$(free_ports 2)
ingest="tcp://127.0.0.1:$port"
publish="tcp://127.0.0.1:$((port + 1))"
learner() {
  "$build/learner/mimic-learner" --dir "$work/L" --ingest "$ingest" --publish "$publish" \
    --reports "" --task keeper --hidden 32 --threads 1 --epochs 1 --min-samples 3000 \
    --dagger-rounds 3 --round-tuples 3000 --round-epochs 4 --exit-when-done --final-wait 5 \
    --checkpoint-every 0.2 --log-file "$work/learner.log" >>"$work/learner.out" 2>&1 &
  learner_pid=$!
  pids+=("$learner_pid")
}
actor() {
  "$build/actor/mimic-actor" --learner "$ingest" --mimic-from "$publish" --actor-id 4 \
    --task keeper --stats-every 0.2 --batch-size 64 --log-file "$work/actor.log" \
    >>"$work/actor.out" 2>&1 &
  actor_pid=$!
  pids+=("$actor_pid")
}
wait_for() {  # wait_for FILE PATTERN SECONDS
  for _ in $(seq 1 $(($3 * 20))); do
    grep -qE "$2" "$1" 2>/dev/null && return 0
    sleep 0.05
  done
  fail "no '$2' in $1 within $3 s"
}
learner
actor
# Mid-round 1: the actor plays round 1's mimic and the learner has stored some of its tuples.
wait_for "$work/actor.log" "event=mimic version=[0-9]+ round=1" 60
wait_for "$work/learner.log" "event=round_start round=1" 60
sleep 0.3
kill -KILL "$learner_pid" "$actor_pid"
wait "$learner_pid" "$actor_pid" 2>/dev/null || true
# Everything acknowledged: the highest dataset size any Ack carried (the learner logs it with
# each ingest line; the actor's last stats line counts what it saw acknowledged).
acked=$(grep -o "acked=[0-9]*" "$work/actor.log" | tail -n 1 | cut -d= -f2)
[[ -n "$acked" && "$acked" -gt 3000 ]] || fail "the actor had not delivered round 1's tuples before the kill (acked=$acked)"
learner
for _ in $(seq 1 600); do
  [[ $(grep -c "daemon=learner event=start " "$work/learner.log") -ge 2 ]] && break
  sleep 0.05
done
[[ $(grep -c "daemon=learner event=start " "$work/learner.log") -ge 2 ]] || fail "the learner did not start again"
stored=$(grep "daemon=learner event=start " "$work/learner.log" | tail -n 1 | grep -o " dataset=[0-9]*" | cut -d= -f2)
(( stored >= acked )) || fail "the restarted learner holds $stored tuples; $acked were acknowledged"
actor
# Bounded: a daemon that never exits fails here with its log, not at ctest's timeout.
wait_exit() {  # wait_exit PID NAME SECONDS
  for _ in $(seq 1 $(($3 * 20))); do
    kill -0 "$1" 2>/dev/null || break
    sleep 0.05
  done
  if kill -0 "$1" 2>/dev/null; then
    fail "the restarted $2 did not exit within $3 s: $(tail -n 5 "$work/$2.log")"
  fi
  wait "$1" || fail "the restarted $2 exited with $?"
}
wait_exit "$learner_pid" learner 240
wait_exit "$actor_pid" actor 60
pids=()
for k in 0 1 2 3; do
  grep -q "event=round_done round=$k " "$work/learner.log" || fail "round $k never finished after the restarts"
done
grep -q "event=snapshot .*final=true" "$work/learner.log" || fail "no final snapshot after the restarts"
# The restarted actor went on as the same id, from the learner's cursor, and played later rounds.
grep "event=connected" "$work/actor.log" | tail -n 1 | grep -q "actor_id=4 .*stored_sequence=[1-9]" ||
  fail "the restarted actor did not resume from the learner's cursor"
grep -qE "event=mimic version=[0-9]+ round=3" "$work/actor.log" || fail "the restarted actor did not reach round 3"
echo "dagger_test: ok (acknowledged $acked before the kill, $stored after the restart)"
