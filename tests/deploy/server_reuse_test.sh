#!/usr/bin/env bash
# One mimic-server, two evaluator runs one after the other, as an HFO user reuses a server: the
# first run says (bye) on its three connections, so the second gets uniform number 1, the goalie
# slot and the trainer port again (it used to be refused with already_have_offline_coach, and the
# server waited for the departed clients every cycle, logging event=missed_cycle for ever).
#
# Usage: tests/deploy/server_reuse_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
build="$1"
source "$(dirname "$0")/ports.sh"
work=$(mktemp -d)
server_pid=""
cleanup() {
  [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; tail -n 20 "$work/server.log" >&2 || true; exit 1; }

port=$(free_ports 2)
[[ -n "$port" ]] || fail "no free ports"
"$build/sim/server/mimic-server" server::port="$port" server::coach_port=$((port + 1)) \
  server::synch_mode=true server::coach=true server::fullstate_l=true server::fullstate_r=true \
  --spin-us 0 >"$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 50); do grep -q "event=start" "$work/server.log" && break; sleep 0.1; done

for run in 1 2; do
  timeout 120 "$build/evaluator/mimic-evaluator" --once --policy stochastic --task keeper \
    --trials 3 --seed 7 --server "127.0.0.1:$port" >"$work/eval$run.log" 2>&1 ||
    fail "evaluator run $run exited $?: $(tail -n 3 "$work/eval$run.log")"
  grep -q "trials=3 " "$work/eval$run.log" || fail "run $run reported no trials"
done
missed_before=$(grep -c "event=missed_cycle" "$work/server.log" || true)
sleep 2  # long enough for a synch timeout, had anyone been waited for
missed_after=$(grep -c "event=missed_cycle" "$work/server.log" || true)
grep -q "already_have_offline_coach" "$work"/eval*.log && fail "the second trainer was refused"
[[ $(grep -c "event=trainer_left reason=bye" "$work/server.log") -eq 2 ]] ||
  fail "the server did not see both trainers say (bye)"
[[ $(grep -c "event=player_left id=.* reason=bye" "$work/server.log") -eq 4 ]] ||
  fail "the server did not see all four players say (bye)"
[[ $(grep -c "event=player_connected side=l unum=1 " "$work/server.log") -eq 2 ]] ||
  fail "the second run's offense player did not get number 1 again"
[[ "$missed_after" == "$missed_before" ]] || fail "the server waited for departed clients"
echo "server_reuse: ok (two runs on one server; every client said (bye))"
