#!/usr/bin/env bash
# The shipped config files load in the real daemons and bring them up, as their services start
# them: deploy/etc/mimic/*.toml (the .deb's /etc/mimic, plain ZeroMQ on loopback) and
# deploy/k8s/base/config/*.toml (the Kubernetes ConfigMap, CURVE on, with keys this build's
# mimic-keygen writes). Each daemon gets `--config FILE` plus, on the command line, temp folders
# and free loopback ports in place of the file's (a flag overrides its config key, which is
# checked in the start lines). Then an actor says Hello to the learner (over CURVE in the second
# round), the evaluator subscribes, and SIGTERM stops all three with exit 0.
#
# Usage: tests/packaging/configs_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
build="$1"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
source "$root/tests/deploy/ports.sh"

learner_bin="$build/learner/mimic-learner"
actor_bin="$build/actor/mimic-actor"
evaluator_bin="$build/evaluator/mimic-evaluator"
keygen_bin="$build/common/transport/keygen/mimic-keygen"

work=$(mktemp -d)
# The daemons started and not yet reaped: pid -> what it is, pid -> its log.
declare -A running_what=() running_log=()
cleanup() {
  local p
  for p in "${!running_what[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in "${!running_what[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
for b in "$learner_bin" "$actor_bin" "$evaluator_bin" "$keygen_bin"; do
  [[ -x "$b" ]] || fail "$b is not built"
done

# start VAR WHAT LOG CMD...: runs CMD in the background, its output in LOG, its pid in VAR; WHAT
# names it in failures. Until stop, it must keep running.
start() {
  local var="$1" what="$2" log="$3"
  shift 3
  "$@" >"$log" 2>&1 &
  running_what[$!]="$what"
  running_log[$!]="$log"
  printf -v "$var" '%s' "$!"
}

# check_running: fails naming the first started daemon that has exited, with its code and log.
check_running() {
  local p rc what log
  for p in "${!running_what[@]}"; do
    if ! kill -0 "$p" 2>/dev/null; then
      rc=0
      wait "$p" || rc=$?
      what="${running_what[$p]}" log="${running_log[$p]}"
      unset "running_what[$p]" "running_log[$p]"
      fail "$what exited ($rc): $(tail -c 1500 "$log")"
    fi
  done
}

# wait_for LOG PATTERN WHAT: until LOG matches PATTERN (30 s at most); fails when a started daemon
# exits first or the time runs out.
wait_for() {
  local log="$1" pattern="$2" what="$3"
  for _ in $(seq 1 300); do
    grep -qE -- "$pattern" "$log" 2>/dev/null && return 0
    check_running
    sleep 0.1
  done
  fail "$what: no /$pattern/ after 30 s: $(tail -c 1500 "$log")"
}

# stop PID: SIGTERM, then the exit code must be 0 (the daemons' clean shutdown) within 30 s.
stop() {
  local pid="$1" rc=0
  local what="${running_what[$pid]}" log="${running_log[$pid]}"
  check_running
  kill -TERM "$pid"
  for _ in $(seq 1 300); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && fail "$what still runs 30 s after SIGTERM: $(tail -c 1500 "$log")"
  unset "running_what[$pid]" "running_log[$pid]"
  wait "$pid" || rc=$?
  [[ $rc -eq 0 ]] || fail "$what exited $rc on SIGTERM, not 0: $(tail -c 1500 "$log")"
}

# The start line must show the command line's value, not the config's (KEY=VALUE in the line).
has() {
  local log="$1" line="$2" kv="$3" what="$4"
  local found
  found=$(grep -E -- "$line" "$log" | head -c 800)
  grep -qF -- " $kv" <<<"$found" ||
    fail "$what: its /$line/ line has no $kv (did the flag not override the config?): $found"
}

# one_round NAME CONFIG_DIR CURVE(0|1) ACTOR_ID: the three daemons with CONFIG_DIR's files.
one_round() {
  local name="$1" cfg="$2" curve="$3" actor_id="$4"
  local dir="$work/$name" base
  mkdir -p "$dir"
  base=$(free_ports 6)
  [[ -n "$base" ]] || fail "no 6 free consecutive ports on 127.0.0.1"
  local ingest="tcp://127.0.0.1:$base" publish="tcp://127.0.0.1:$((base + 1))"
  local reports="tcp://127.0.0.1:$((base + 2))"
  # A config's metrics address (0.0.0.0 in the pods', off in /etc/mimic's) moves to loopback.
  local m_learner="127.0.0.1:$((base + 3))" m_actor="127.0.0.1:$((base + 4))"
  local m_evaluator="127.0.0.1:$((base + 5))"
  local learner_keys=() actor_keys=() evaluator_keys=() id_args=()
  if (( curve )); then
    "$keygen_bin" --dir "$dir/keys" learner actors/actor evaluators/evaluator \
      >"$dir/keygen.log" 2>&1 || fail "mimic-keygen: $(cat "$dir/keygen.log")"
    learner_keys=(--curve-key "$dir/keys/learner.key" --curve-actors "$dir/keys/actors"
                  --curve-evaluators "$dir/keys/evaluators")
    actor_keys=(--curve-key "$dir/keys/actors/actor.key" --learner-key "$dir/keys/learner.pub")
    evaluator_keys=(--curve-key "$dir/keys/evaluators/evaluator.key"
                    --learner-key "$dir/keys/learner.pub")
  fi
  [[ -z "$actor_id" ]] || id_args=(--actor-id "$actor_id")
  for f in learner actor evaluator; do
    [[ -f "$cfg/$f.toml" ]] || fail "$cfg/$f.toml is missing"
  done

  local learner_pid actor_pid evaluator_pid
  start learner_pid "mimic-learner --config $cfg/learner.toml" "$dir/learner.log" \
    "$learner_bin" --config "$cfg/learner.toml" \
    --dir "$dir/learner" --ingest "$ingest" --publish "$publish" --reports "$reports" \
    --metrics "$m_learner" "${learner_keys[@]}"
  wait_for "$dir/learner.log" "event=start " "mimic-learner --config $cfg/learner.toml"
  has "$dir/learner.log" "event=start " "dir=$dir/learner" "mimic-learner ($name)"
  has "$dir/learner.log" "event=start " "ingest=$ingest" "mimic-learner ($name)"
  local curve_state=off
  (( ! curve )) || curve_state=on
  has "$dir/learner.log" "event=start " "curve=$curve_state" "mimic-learner ($name)"

  start actor_pid "mimic-actor --config $cfg/actor.toml" "$dir/actor.log" \
    "$actor_bin" --config "$cfg/actor.toml" --learner "$ingest" --metrics "$m_actor" \
    "${id_args[@]}" "${actor_keys[@]}"
  if [[ -n "$actor_id" ]]; then
    wait_for "$dir/learner.log" "event=hello actor=$actor_id role=\"?actor" \
      "mimic-learner ($name), waiting for actor $actor_id's Hello"
  else
    wait_for "$dir/learner.log" "event=hello actor=[0-9]+ .*assigned=true" \
      "mimic-learner ($name), waiting for an actor's Hello asking for an id"
  fi
  wait_for "$dir/actor.log" "event=start actor_id=" "mimic-actor --config $cfg/actor.toml"

  start evaluator_pid "mimic-evaluator --config $cfg/evaluator.toml" "$dir/evaluator.log" \
    "$evaluator_bin" --config "$cfg/evaluator.toml" \
    --snapshots "$publish" --reports "$reports" --out "$dir/evaluator" --metrics "$m_evaluator" \
    "${evaluator_keys[@]}"
  wait_for "$dir/evaluator.log" "event=start " "mimic-evaluator --config $cfg/evaluator.toml"
  has "$dir/evaluator.log" "event=start " "out=$dir/evaluator" "mimic-evaluator ($name)"
  has "$dir/evaluator.log" "event=start " "snapshots=$publish" "mimic-evaluator ($name)"
  sleep 1  # the actor plays and delivers; nothing may have failed meanwhile
  # Each serves its metrics where the command line said.
  local m
  for m in "learner $m_learner mimic_learner_dataset_tuples" "actor $m_actor mimic_actor_tuples_played_total" \
           "evaluator $m_evaluator mimic_evaluator_evaluations_total"; do
    set -- $m
    curl -sf "http://$2/metrics" | grep -q "^$3" || fail "mimic-$1 ($name) serves no $3 at http://$2/metrics"
  done

  stop "$actor_pid"
  stop "$evaluator_pid"
  stop "$learner_pid"
  grep -q "event=exit" "$dir/learner.log" || fail "mimic-learner ($name) logged no event=exit"
  if grep -E "level=(error|critical)" "$dir"/*.log; then
    fail "$name: a daemon logged an error (above)"
  fi
  echo "$name: learner, actor and evaluator came up with $cfg and stopped cleanly"
}

one_round etc "$root/deploy/etc/mimic" 0 3
one_round k8s "$root/deploy/k8s/base/config" 1 ""
echo "configs ok"
