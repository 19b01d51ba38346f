#!/usr/bin/env bash
# Debian's real Prometheus scrapes a short run: a learner, two actors and an evaluator, each with
# --metrics, with deploy/prometheus/prometheus.yml (its ports replaced by free ones, a 200 ms
# scrape interval: the actors' 4000 trials take about two seconds). Asserted through Prometheus's HTTP API: the learner's stored-tuple counter equals the
# learner's own count (its event=stopped line) and the sum of what the actors say they had
# acknowledged; the actors' and the evaluator's series arrived; no target was down.
#
# Usage: tests/deploy/prometheus_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
build="$1"
source "$(dirname "$0")/ports.sh"
command -v prometheus >/dev/null || { echo "SKIP: no prometheus binary (Debian package prometheus)"; exit 77; }
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log; do echo "---- $f" >&2; grep -v "event=stats\|event=ingest" "$f" | tail -n 8 >&2; done
  exit 1
}

base=$(free_ports 8)
[[ -n "$base" ]] || fail "no free ports"
ingest=$base publish=$((base + 1)) reports=$((base + 2))
m_learner=$((base + 3)) m_actor1=$((base + 4)) m_actor2=$((base + 5)) m_eval=$((base + 6))
prom=$((base + 7))

sed -e "s/scrape_interval: 15s/scrape_interval: 200ms/" \
    -e "s/127.0.0.1:9101/127.0.0.1:$m_learner/" \
    -e "s/\"127.0.0.1:9102\"/\"127.0.0.1:$m_actor1\", \"127.0.0.1:$m_actor2\"/" \
    -e "s/127.0.0.1:9103/127.0.0.1:$m_eval/" deploy/prometheus/prometheus.yml >"$work/prometheus.yml"
grep -q "$m_actor2" "$work/prometheus.yml" || fail "deploy/prometheus/prometheus.yml no longer has the targets this test rewrites"
prometheus --config.file="$work/prometheus.yml" --storage.tsdb.path="$work/tsdb" \
  --web.listen-address="127.0.0.1:$prom" >"$work/prometheus.log" 2>&1 &
pids+=($!)

"$build/evaluator/mimic-evaluator" --snapshots "tcp://127.0.0.1:$publish" \
  --reports "tcp://127.0.0.1:$reports" --trials 2 --out "$work/eval" \
  --metrics "127.0.0.1:$m_eval" >"$work/evaluator.log" 2>&1 &
pids+=($!)
actor_pids=()
for i in 1 2; do
  port_var="m_actor$i"
  "$build/actor/mimic-actor" --learner "tcp://127.0.0.1:$ingest" --trials 4000 --batch-size 64 \
    --metrics "127.0.0.1:${!port_var}" >"$work/actor$i.log" 2>&1 &
  actor_pids+=($!)
  pids+=($!)
done

# query EXPR: the value of the first sample of an instant query ("" when there is none).
query() {
  curl -sf --get "http://127.0.0.1:$prom/api/v1/query" --data-urlencode "query=$1" |
    python3 -c 'import json,sys; r=json.load(sys.stdin)["data"]["result"]; print(r[0]["value"][1] if r else "")'
}
# The actors wait for their learner; it starts once Prometheus scrapes them, so their counters
# are watched while they play.
up=""
for _ in $(seq 1 100); do
  up=$(query 'count(up{job="mimic-actor"} == 1)' || true)
  [[ "$up" == 2 ]] && break
  sleep 0.2
done
[[ "$up" == 2 ]] || fail "Prometheus does not scrape both actors (up: ${up:-none})"
"$build/learner/mimic-learner" --dir "$work/learner" --ingest "tcp://127.0.0.1:$ingest" \
  --publish "tcp://127.0.0.1:$publish" --reports "tcp://127.0.0.1:$reports" --hidden 16 \
  --threads 1 --epochs 0 --min-samples 500 --snapshot-every 50 --checkpoint-every 0 --no-fsync \
  --metrics "127.0.0.1:$m_learner" >"$work/learner.log" 2>&1 &
learner=$!
pids+=($learner)
# The actors run while Prometheus scrapes them, then finish their trials and exit.
for p in "${actor_pids[@]}"; do wait "$p" || fail "an actor exited $?"; done
acked=0
for i in 1 2; do
  a=$(grep "event=stats" "$work/actor$i.log" | tail -n 1 | sed -E 's/.* acked=([0-9]+).*/\1/')
  [[ "$a" =~ ^[0-9]+$ ]] || fail "actor $i logged no acked count"
  acked=$((acked + a))
done
# The learner's counter, scraped after the actors are done, reaches what they had acknowledged.
stored=""
for _ in $(seq 1 60); do
  stored=$(query 'mimic_learner_tuples_stored_total' || true)
  [[ "$stored" == "$acked" ]] && break
  sleep 0.5
done
[[ "$stored" == "$acked" ]] || fail "Prometheus has mimic_learner_tuples_stored_total=$stored; the actors acknowledged $acked"
for _ in $(seq 1 60); do
  e=$(query 'mimic_evaluator_evaluations_total' || true)
  [[ -n "$e" && "$e" != 0 ]] && break
  sleep 0.5
done
[[ -n "$e" && "$e" != 0 ]] || fail "Prometheus has no evaluation from the evaluator (mimic_evaluator_evaluations_total=$e)"
# The actors have exited (their series are stale now); what was scraped while they ran is kept.
series=$(query 'count(max_over_time(mimic_actor_tuples_acknowledged_total[10m]))')
[[ "$series" == 2 ]] || fail "Prometheus has ${series:-no} actor series of mimic_actor_tuples_acknowledged_total, not 2"
seen=$(query 'sum(max_over_time(mimic_actor_tuples_acknowledged_total[10m]))')
python3 -c "import sys; sys.exit(not 0 < float('$seen') <= $acked)" ||
  fail "the actors' scraped acknowledged tuples ($seen) are not in (0, $acked]"
learner_up=$(query 'up{job="mimic-learner"}')
[[ "$learner_up" == 1 ]] || fail "the learner's target is not up ($learner_up)"

kill -TERM "$learner"
wait "$learner" || fail "the learner exited $?"
own=$(grep "event=stopped" "$work/learner.log" | sed -E 's/.* tuples=([0-9]+).*/\1/')
[[ "$own" == "$stored" ]] || fail "the learner counted $own tuples itself; Prometheus saw $stored"
echo "prometheus: ok (stored=$stored acked=$acked evaluations=$e)"
