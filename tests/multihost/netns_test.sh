#!/usr/bin/env bash
# The daemons on four "hosts": network namespaces learner, actor1, actor2 and evaluator, each leaf
# joined to the learner's namespace by a veth pair of its own (a star; the learner does not
# forward, so the leaves reach only the learner). CURVE is on: keys from mimic-keygen, the learner
# binding all three sockets on `tcp://*:PORT` and admitting the actors' and the evaluator's public
# keys; the clients connect to the learner's one service address (10.213.0.1, on its loopback)
# with the learner's public key.
#
# actor1's uplink is paced by tc tbf (2 Mbit/s), so its stream lasts long enough to be cut: mid-run
# its link is cut (`ip link set down` on the learner's end) for 5 s and restored, then made lossy
# for 5 s (tc netem loss 30% delay 20ms on both ends; where the kernel has no netem, nftables
# drops 30% of the packets both ways, with no added delay, and the test says so; with neither, the
# loss phase is skipped with a NOTE). Then it asserts:
#   1. every tuple acknowledged is stored exactly once: per actor, the tuples its last stats line
#      counts as acknowledged (`acked=`) equal the tuples of its id in the learner's dataset.log,
#      no (actor, trial, step) is stored twice, and the learner's own count agrees;
#   2. actor1 resumed on its own after the cut: a new connection (`event=connected`) after the
#      cut, all its trials played and acknowledged, exit 0;
#   3. the evaluator saw the snapshots: it evaluated at least one and exited on the final one,
#      and reports.jsonl in the learner's folder has its reports.
#
# Usage: tests/multihost/netns_test.sh BUILD_DIR|BIN_DIR
#   BUILD_DIR: a CMake build tree (learner/mimic-learner, actor/mimic-actor, ...); BIN_DIR: a
#   folder holding the binaries flat (mimic-learner, mimic-actor, mimic-evaluator, mimic-keygen).
# Exit 0 passed, 1 failed, 77 skipped (not root, no network namespaces, no tc). MULTIHOST_KEEP=1
# keeps the work folder (logs, state, keys).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:?usage: netns_test.sh BUILD_DIR|BIN_DIR}"
t0=$(date +%s.%N)
skip() { echo "SKIP: multihost.netns: $*"; exit 77; }
elapsed() { awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
say() { echo "[$(elapsed) s] $*"; }

find_bin() {  # find_bin NAME SUBDIR: the binary in BUILD_DIR/SUBDIR or flat in BIN_DIR
  local p
  for p in "$build/$2/$1" "$build/$1"; do
    [[ -x "$p" ]] && { echo "$(cd "$(dirname "$p")" && pwd)/$1"; return 0; }
  done
  echo "FAIL: no $1 in $build/$2 or $build" >&2
  exit 1
}
learner_bin=$(find_bin mimic-learner learner)
actor_bin=$(find_bin mimic-actor actor)
evaluator_bin=$(find_bin mimic-evaluator evaluator)
keygen_bin=$(find_bin mimic-keygen common/transport/keygen)

(( EUID == 0 )) || skip "not root (network namespaces and tc need root)"
for tool in ip tc python3; do
  command -v "$tool" >/dev/null || skip "no '$tool' on PATH (Debian: iproute2, python3)"
done

# --- names, addresses, teardown ------------------------------------------------------------------
p="mh$$"
ns_l="$p-learner" ns_a1="$p-actor1" ns_a2="$p-actor2" ns_e="$p-evaluator"
learner_ip=10.213.0.1  # the learner's service address (its loopback), what every client dials
work=$(mktemp -d "${TMPDIR:-/tmp}/mimic-multihost.XXXXXX")
namespaces=()
declare -A pid_of=()

cleanup() {
  local rc=$? name ns pid
  trap - EXIT INT TERM
  for name in "${!pid_of[@]}"; do kill -TERM "${pid_of[$name]}" 2>/dev/null || true; done
  for _ in $(seq 1 30); do
    local alive=0
    for name in "${!pid_of[@]}"; do kill -0 "${pid_of[$name]}" 2>/dev/null && alive=1; done
    (( alive )) || break
    sleep 0.1
  done
  for name in "${!pid_of[@]}"; do kill -KILL "${pid_of[$name]}" 2>/dev/null || true; done
  for ns in "${namespaces[@]}"; do
    # Anything still running in one of our namespaces was started by this script.
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null || true; done
    ip netns del "$ns" 2>/dev/null || true
  done
  if [[ "${MULTIHOST_KEEP:-0}" == 1 ]]; then echo "work folder kept: $work"; else rm -rf "$work"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
  echo "FAIL: multihost.netns: $*" >&2
  local f
  for f in "$work"/*.log "$work"/*.out; do
    [[ -s "$f" ]] || continue
    # A daemon's .out repeats its .log: shown only when there is no .log (a crash before it).
    [[ "$f" == *.out && -s "${f%.out}.log" ]] && continue
    echo "--- $f (last 25 lines but the periodic stats; then the last of those)" >&2
    grep -vE "event=(ingest|stats) " "$f" | tail -n 25 >&2 || true
    grep -E "event=(ingest|stats) " "$f" | tail -n 1 >&2 || true
  done
  echo "--- after $(elapsed) s" >&2
  exit 1
}

# --- the four hosts ------------------------------------------------------------------------------
ip netns add "$ns_l" 2>"$work/netns.err" || skip "cannot create a network namespace: $(head -n 1 "$work/netns.err")"
namespaces+=("$ns_l")
for ns in "$ns_a1" "$ns_a2" "$ns_e"; do
  ip netns add "$ns" || fail "ip netns add $ns"
  namespaces+=("$ns")
done
for ns in "${namespaces[@]}"; do ip -n "$ns" link set lo up; done
ip -n "$ns_l" addr add "$learner_ip/32" dev lo
k=0
for ns in "$ns_a1" "$ns_a2" "$ns_e"; do
  k=$((k + 1))
  hub="to-${ns#"$p-"}"; hub="${hub:0:15}"
  # Both ends are made inside the namespaces: nothing of the test touches the host's own network.
  ip -n "$ns_l" link add "$hub" type veth peer name uplink netns "$ns" || fail "veth $hub <-> $ns"
  ip -n "$ns_l" addr add "10.213.$k.1/30" dev "$hub"
  ip -n "$ns" addr add "10.213.$k.2/30" dev uplink
  ip -n "$ns_l" link set "$hub" up
  ip -n "$ns" link set uplink up
  ip -n "$ns" route add default via "10.213.$k.1"
done
a1_hub="to-actor1"
# A new namespace does not forward: each leaf reaches the learner and nothing else.
[[ $(ip netns exec "$ns_l" cat /proc/sys/net/ipv4/ip_forward) == 0 ]] ||
  fail "the learner's namespace forwards IPv4: the leaves would reach each other"

# tc: actor1's uplink paced at 2 Mbit/s (about 850 tuples/s), so its 250 trials take ~20 s of
# sending and the cut lands mid-stream however fast the machine is.
pace=(tbf rate 2mbit burst 32kbit latency 400ms)
ip netns exec "$ns_a1" tc qdisc add dev uplink root "${pace[@]}" 2>"$work/tc.err" ||
  skip "tc cannot add a tbf qdisc in a namespace: $(head -n 1 "$work/tc.err")"
loss_mode=none
if ip netns exec "$ns_l" tc qdisc add dev "$a1_hub" root netem delay 1ms 2>"$work/netem.err"; then
  ip netns exec "$ns_l" tc qdisc del dev "$a1_hub" root
  loss_mode=netem
elif command -v nft >/dev/null && ip netns exec "$ns_a1" nft add table netdev mhprobe 2>/dev/null; then
  ip netns exec "$ns_a1" nft delete table netdev mhprobe
  loss_mode=nft
  echo "NOTE: multihost.netns: tc netem is not available here ($(head -n 1 "$work/netem.err"));" \
       "the loss phase drops 30% of actor1's packets both ways with nftables instead, WITHOUT the 20 ms delay"
else
  echo "NOTE: multihost.netns: tc netem is not available here ($(head -n 1 "$work/netem.err")) and nftables" \
       "(nft) is missing: the LOSS PHASE IS SKIPPED; only the link cut is tested"
fi

# --- keys and daemons ----------------------------------------------------------------------------
keys="$work/keys"
"$keygen_bin" --dir "$keys" learner actors/actor1 actors/actor2 evaluators/evaluator >"$work/keygen.out" 2>&1 ||
  fail "mimic-keygen exited with $?"

start() {  # start NAME NAMESPACE COMMAND...: in the background, its pid in pid_of[NAME]
  local name="$1" ns="$2"
  shift 2
  ip netns exec "$ns" "$@" >"$work/$name.out" 2>&1 &
  pid_of[$name]=$!
}
wait_for() {  # wait_for FILE REGEX SECONDS WHAT
  local deadline=$((SECONDS + $3))
  until grep -qE "$2" "$1" 2>/dev/null; do
    (( SECONDS < deadline )) || fail "$4: no '$2' in $(basename "$1") within $3 s"
    sleep 0.1
  done
}
wait_exit() {  # wait_exit NAME SECONDS: its exit status in exit_of[NAME]
  local deadline=$((SECONDS + $2)) rc=0
  while kill -0 "${pid_of[$1]}" 2>/dev/null; do
    (( SECONDS < deadline )) || fail "$1 did not exit within $2 s"
    sleep 0.1
  done
  wait "${pid_of[$1]}" || rc=$?
  unset "pid_of[$1]"
  exit_of[$1]=$rc
}
declare -A exit_of=()
stat_of() {  # stat_of LOG FIELD: FIELD of the last event=stats line (0 before the first)
  local v
  v=$(grep "event=stats " "$1" 2>/dev/null | tail -n 1 | grep -oE " $2=[0-9]+" | cut -d= -f2 || true)
  echo "${v:-0}"
}
count() { grep -c -- "$2" "$1" 2>/dev/null || true; }

start learner "$ns_l" "$learner_bin" --dir "$work/state" --log-level info --log-file "$work/learner.log" \
  --ingest 'tcp://*:5555' --publish 'tcp://*:5556' --reports 'tcp://*:5557' \
  --curve-key "$keys/learner.key" --curve-actors "$keys/actors" --curve-evaluators "$keys/evaluators" \
  --hidden 16 --threads 1 --epochs 3 --min-samples 10000 --snapshot-every 20 --checkpoint-every 0 \
  --stats-every 1
wait_for "$work/learner.log" "event=start .*curve=on" 30 "the learner did not start"
grep -q "event=curve allowed_actors=2 allowed_evaluators=1" "$work/learner.log" ||
  fail "the learner does not admit the 2 actor keys and the evaluator key: $(grep 'event=curve' "$work/learner.log")"

start evaluator "$ns_e" "$evaluator_bin" --log-level info --log-file "$work/evaluator.log" \
  --snapshots "tcp://$learner_ip:5556" --reports "tcp://$learner_ip:5557" \
  --curve-key "$keys/evaluators/evaluator.key" --learner-key "$keys/learner.pub" \
  --trials 3 --out "$work/evaluations" --evaluator-id evaluator-ns --exit-on-final
actor() {  # actor NAME NAMESPACE TRIALS LEVEL: no --actor-id, the learner assigns one
  start "$1" "$2" "$actor_bin" --log-level "$4" --log-file "$work/$1.log" \
    --learner "tcp://$learner_ip:5555" --curve-key "$keys/actors/$1.key" --learner-key "$keys/learner.pub" \
    --trials "$3" --batch-size 64 --queue 8 --ack-timeout 2 --stats-every 0.5
}
actor1_trials=250
actor actor1 "$ns_a1" "$actor1_trials" debug
actor actor2 "$ns_a2" 60 info
say "learner, evaluator, actor1 ($actor1_trials trials, paced uplink) and actor2 (60 trials) started; loss phase: $loss_mode"

# --- the cut -------------------------------------------------------------------------------------
deadline=$((SECONDS + 60))
until (( $(stat_of "$work/actor1.log" acked) >= 3000 )); do
  (( SECONDS < deadline )) || fail "actor1 had not got 3000 tuples acknowledged within 60 s (acked=$(stat_of "$work/actor1.log" acked))"
  kill -0 "${pid_of[actor1]}" 2>/dev/null || fail "actor1 exited before the cut"
  sleep 0.1
done
acked_cut=$(stat_of "$work/actor1.log" acked)
trial_cut=$(stat_of "$work/actor1.log" next_trial_id)
connected_cut=$(count "$work/actor1.log" "event=connected ")
queued_cut=$(stat_of "$work/actor1.log" queued)
(( trial_cut < actor1_trials && queued_cut > 0 )) ||
  fail "actor1 was not sending when the cut came (next_trial_id=$trial_cut of $actor1_trials, queued=$queued_cut)"
ip -n "$ns_l" link set dev "$a1_hub" down || fail "ip link set $a1_hub down"
say "cut: actor1's link down (acked=$acked_cut, queued=$queued_cut batches, next_trial_id=$trial_cut of $actor1_trials)"
sleep 5
kill -0 "${pid_of[actor1]}" 2>/dev/null || fail "actor1 exited during the cut"
acked_in_cut=$(stat_of "$work/actor1.log" acked)
ip -n "$ns_l" link set dev "$a1_hub" up || fail "ip link set $a1_hub up"
say "restored: actor1's link up (acked=$acked_in_cut at the end of the cut, $(count "$work/actor1.log" "event=ack_timeout") ack timeouts so far)"

# It must come back by itself: a new connection, then more acknowledged.
deadline=$((SECONDS + 40))
until (( $(count "$work/actor1.log" "event=connected ") > connected_cut )); do
  (( SECONDS < deadline )) || fail "actor1 did not connect again within 40 s of the link's return"
  kill -0 "${pid_of[actor1]}" 2>/dev/null || fail "actor1 exited before it connected again"
  sleep 0.1
done
resumed_line=$(grep "event=connected " "$work/actor1.log" | tail -n 1)
say "actor1 connected again: ${resumed_line#*event=}"
deadline=$((SECONDS + 30))
until (( $(stat_of "$work/actor1.log" acked) > acked_in_cut )); do
  (( SECONDS < deadline )) || fail "actor1 connected again but nothing more was acknowledged within 30 s (acked=$acked_in_cut)"
  sleep 0.1
done

# --- the lossy link ------------------------------------------------------------------------------
if [[ "$loss_mode" != none ]]; then
  kill -0 "${pid_of[actor1]}" 2>/dev/null ||
    fail "actor1 finished before the loss phase: its job is too short here (raise actor1_trials)"
  acked_loss=$(stat_of "$work/actor1.log" acked)
  if [[ "$loss_mode" == netem ]]; then
    ip netns exec "$ns_l" tc qdisc add dev "$a1_hub" root netem loss 30% delay 20ms || fail "tc netem on $a1_hub"
    ip netns exec "$ns_a1" tc qdisc replace dev uplink root netem loss 30% delay 20ms rate 2mbit ||
      fail "tc netem on actor1's uplink"
  else
    ip netns exec "$ns_a1" nft -f - <<'EOF' || fail "nft: the loss rules"
table netdev mimic_loss {
  chain out { type filter hook egress device "uplink" priority 0; numgen random mod 100 < 30 counter drop; }
  chain in { type filter hook ingress device "uplink" priority 0; numgen random mod 100 < 30 counter drop; }
}
EOF
  fi
  say "loss: 30% of actor1's packets dropped both ways ($loss_mode) from acked=$acked_loss"
  sleep 5
  if [[ "$loss_mode" == netem ]]; then
    dropped=$(ip netns exec "$ns_l" tc -s qdisc show dev "$a1_hub" | grep -oE "dropped [0-9]+" | head -n 1 | cut -d' ' -f2)
    dropped="${dropped:-?} learner-side, $(ip netns exec "$ns_a1" tc -s qdisc show dev uplink | grep -oE "dropped [0-9]+" | head -n 1 | cut -d' ' -f2) actor1-side"
    ip netns exec "$ns_l" tc qdisc del dev "$a1_hub" root || fail "tc qdisc del on $a1_hub"
    ip netns exec "$ns_a1" tc qdisc replace dev uplink root "${pace[@]}" || fail "tc tbf back on actor1's uplink"
  else
    dropped=$(ip netns exec "$ns_a1" nft list table netdev mimic_loss | grep -oE "packets [0-9]+" | awk '{ n += $2 } END { print n + 0 }')
    ip netns exec "$ns_a1" nft delete table netdev mimic_loss || fail "nft: removing the loss rules"
    (( dropped > 0 )) || fail "the loss phase dropped no packet of actor1's (nftables counters)"
  fi
  say "loss removed ($dropped packets dropped; acked=$(stat_of "$work/actor1.log" acked), $(count "$work/actor1.log" "event=connected ") connections, $(count "$work/actor1.log" "event=ack_timeout") ack timeouts so far)"
fi

# --- the end of the job --------------------------------------------------------------------------
wait_exit actor1 120
wait_exit actor2 60
say "actors exited: actor1 ${exit_of[actor1]}, actor2 ${exit_of[actor2]}"
wait_exit evaluator 60
say "evaluator exited ${exit_of[evaluator]}"
kill -TERM "${pid_of[learner]}"
wait_exit learner 60
say "learner exited ${exit_of[learner]}"

for name in actor1 actor2 evaluator learner; do
  (( exit_of[$name] == 0 )) || fail "$name exited with ${exit_of[$name]}"
done

# --- 1. every acknowledged tuple stored exactly once ---------------------------------------------
python3 "$here/count_dataset.py" "$work/state/dataset.log" >"$work/stored.txt" 2>"$work/stored.err" ||
  fail "reading dataset.log: $(cat "$work/stored.err")"
stored_field() { grep -E "^$1 " "$work/stored.txt" | grep -oE " $2=[0-9]+" | cut -d= -f2; }
total_stored=$(stored_field total tuples)
total_duplicates=$(stored_field total duplicate_tuples)
sum_acked=0
for name in actor1 actor2; do
  log="$work/$name.log"
  id=$(grep -oE "event=start actor_id=[0-9]+" "$log" | head -n 1 | cut -d= -f3)
  [[ -n "$id" ]] || fail "$name logged no event=start actor_id="
  acked=$(stat_of "$log" acked)
  played=$(stat_of "$log" tuples)
  refused=$(stat_of "$log" refused)
  stored=$(stored_field "actor=$id" tuples)
  dups=$(stored_field "actor=$id" duplicate_tuples)
  grep -q "event=stats " "$log" || fail "$name logged no event=stats line"
  [[ -n "$stored" ]] || fail "$name (actor $id) acknowledged $acked tuples; dataset.log holds none of actor $id"
  (( refused == 0 )) || fail "$name had $refused batches refused"
  (( dups == 0 )) || fail "$name (actor $id): $dups tuples are stored more than once in dataset.log ($stored records, $acked acknowledged)"
  (( stored == acked )) ||
    fail "$name (actor $id): the actor counts $acked tuples acknowledged, dataset.log holds $stored of them"
  (( played == acked )) || fail "$name (actor $id) played $played tuples but $acked were acknowledged"
  echo "$name: actor_id=$id played=$played acked=$acked stored=$stored duplicates_stored=$dups" \
       "resent=$(stat_of "$log" resent) duplicate_acks=$(stat_of "$log" duplicates) reconnects=$(stat_of "$log" reconnects)"
  sum_acked=$((sum_acked + acked))
done
(( total_stored == sum_acked )) ||
  fail "dataset.log holds $total_stored tuples, the actors' acknowledged tuples add up to $sum_acked (other ids: $(grep -v '^total' "$work/stored.txt" | tr '\n' ' '))"
(( total_duplicates == 0 )) || fail "$total_duplicates tuples are stored more than once in dataset.log"
learner_dataset=$(grep -oE "event=stopped dataset=[0-9]+" "$work/learner.log" | tail -n 1 | cut -d= -f3)
learner_dup_batches=$(grep -oE "event=stopped .* duplicates=[0-9]+" "$work/learner.log" | tail -n 1 | grep -oE "duplicates=[0-9]+$" | cut -d= -f2)
(( learner_dataset == total_stored )) ||
  fail "the learner's event=stopped says dataset=$learner_dataset, dataset.log holds $total_stored tuples"
echo "learner: dataset=$learner_dataset duplicate_batches_answered=$learner_dup_batches $(grep -c 'event=hello ' "$work/learner.log") hellos ($(grep -oE 'session_start=[a-z_]+' "$work/learner.log" | sort | uniq -c | awk '{ printf "%s%s %s", (NR > 1 ? ", " : ""), $1, $2 }'))"

# --- 2. actor1 resumed on its own after the cut ---------------------------------------------------
played_trials=$(stat_of "$work/actor1.log" next_trial_id)
(( played_trials == actor1_trials )) || fail "actor1 played $played_trials of its $actor1_trials trials"
grep -q "event=exit status=ok" "$work/actor1.log" || fail "actor1 did not log event=exit status=ok"
connections=$(count "$work/actor1.log" "event=connected ")
(( connections > connected_cut )) ||
  fail "actor1 has $connections event=connected lines, $connected_cut before the cut: it never connected again"
reconnects=$(stat_of "$work/actor1.log" reconnects)
(( reconnects >= 1 )) || fail "actor1 counts reconnects=$reconnects after a 5 s cut"
echo "actor1: $connections connections ($connected_cut before the cut), reconnects=$reconnects," \
     "$(count "$work/actor1.log" "event=ack_timeout") ack timeouts, resending= after the cut: $(grep "event=connected " "$work/actor1.log" | tail -n +$((connected_cut + 1)) | grep -oE 'resending=[0-9]+' | cut -d= -f2 | tr '\n' ' ')"

# --- 3. the evaluator saw the snapshots -----------------------------------------------------------
evaluated=$(grep -oE "event=exit status=[a-z_]+ evaluated=[0-9]+" "$work/evaluator.log" | tail -n 1 | grep -oE "[0-9]+$" || true)
(( ${evaluated:-0} >= 1 )) || fail "the evaluator evaluated ${evaluated:-no} snapshots"
grep -q "event=eval .*final=true" "$work/evaluator.log" || fail "the evaluator did not evaluate the final snapshot"
reports=$(grep -cE '"evaluator_id": *"evaluator-ns"' "$work/state/reports.jsonl" 2>/dev/null || true)
(( ${reports:-0} >= 1 )) ||
  fail "reports.jsonl in the learner's folder has ${reports:-no} lines from evaluator-ns (the evaluator evaluated $evaluated)"
(( reports == evaluated )) ||
  fail "the evaluator evaluated $evaluated snapshots, reports.jsonl has $reports of its reports"
versions=$(grep -oE "event=eval version=[0-9]+" "$work/evaluator.log" | cut -d= -f3 | tr '\n' ' ')
echo "evaluator: evaluated=$evaluated (versions $versions) reports_in_learner=$reports"

say "PASS (loss phase: $loss_mode)"
