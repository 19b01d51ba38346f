#!/usr/bin/env bash
# mimic-improve-demo on a tiny run, twice with the same seed: both runs print the same lines (the
# wall times aside), and every stage reports, for PA-DDPG and MP-DQN (tests/improve/CMakeLists.txt:
# improve.demo).
# Usage: tests/improve/demo_test.sh PATH_TO_mimic-improve-demo
set -euo pipefail
demo="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(--bc-trials 30 --bc-epochs 2 --eval-trials 30 --pretrain-trials 6 --pretrain-updates 100
      --updates 600 --eval-every 300 --publish-every 50 --seed 4)
strip() { sed -E 's/ (seconds|eval_seconds|update_seconds|updates_per_second)=[0-9.]+//g'; }
"$demo" "${args[@]}" | strip > "$work/a"
"$demo" "${args[@]}" | strip > "$work/b"
cmp "$work/a" "$work/b" || { diff "$work/a" "$work/b" | head -20; echo "demo: not deterministic" >&2; exit 1; }
for line in "policy=teacher" "event=bc_trained" "policy=bc_mimic" "event=critic_pretrained" \
            "event=improve updates=300 " "event=improve updates=600 " "policy=improved" "event=done"; do
  grep -q -- "$line" "$work/a" || { cat "$work/a"; echo "demo: no '$line'" >&2; exit 1; }
done
# 600 updates published every 50: the acting version is 13 at the end, and the lag is counted.
grep -q "event=improve updates=600 .* version=13 " "$work/a" || { cat "$work/a"; echo "demo: version" >&2; exit 1; }
grep -q "event=improve updates=600 .* lag_max=[1-9]" "$work/a" || { cat "$work/a"; echo "demo: lag" >&2; exit 1; }
# The keeper task with every stability option, the gradient probe and the from-scratch arm: also
# the same lines twice.
more=(--task keeper --beta1 0.95 --clip-norm 10 --twin-critics --target-noise 0.2 --normalize-q
      --actor-start 100 --actor-every 2 --probe-batches 2 --probe-trials 10 --check-states 4 --q-filter)
"$demo" "${args[@]}" "${more[@]}" | strip > "$work/k1"
"$demo" "${args[@]}" "${more[@]}" | strip > "$work/k2"
cmp "$work/k1" "$work/k2" || { diff "$work/k1" "$work/k2" | head -20; echo "demo: keeper not deterministic" >&2; exit 1; }
for line in "event=probe when=pretrained" "event=probe_step when=improved direction=q" \
            "direction=bc" "event=critic_check when=improved slot=all" "policy=improved"; do
  grep -q -- "$line" "$work/k1" || { cat "$work/k1"; echo "demo: no '$line'" >&2; exit 1; }
done
# The check's replays are the trials they replay (the simulator deterministic for a trial's seeds).
grep "event=critic_check" "$work/k1" | grep -qv "replay_mismatches=0" && { echo "demo: replay mismatch" >&2; exit 1; }
cmp -s "$work/a" "$work/k1" && { echo "demo: --task keeper changed nothing" >&2; exit 1; }
"$demo" "${args[@]}" --from-scratch | strip > "$work/f"
grep -q "policy=fresh_actor" "$work/f" || { cat "$work/f"; echo "demo: no fresh actor" >&2; exit 1; }
grep -q "event=improve updates=600 .* bc_weight=0.000" "$work/f" || { cat "$work/f"; echo "demo: BC term from scratch" >&2; exit 1; }
# --algo pa-ddpg is the default, bit for bit; MP-DQN twice (with the margin term) the same lines,
# every stage reported; from scratch too; an unknown algorithm refused.
"$demo" "${args[@]}" --algo pa-ddpg | strip > "$work/p"
cmp "$work/a" "$work/p" || { diff "$work/a" "$work/p" | head -20; echo "demo: --algo pa-ddpg is not the default" >&2; exit 1; }
"$demo" "${args[@]}" --algo mp-dqn --q-margin 1 | strip > "$work/m1"
"$demo" "${args[@]}" --algo mp-dqn --q-margin 1 | strip > "$work/m2"
cmp "$work/m1" "$work/m2" || { diff "$work/m1" "$work/m2" | head -20; echo "demo: mp-dqn not deterministic" >&2; exit 1; }
for line in "policy=bc_mimic" "event=critic_pretrained" "event=q_agreement when=pretrained" \
            "policy=mp_dqn_pretrained" "event=improve updates=300 " "event=q_agreement when=improved" \
            "policy=improved" "event=done"; do
  grep -q -- "$line" "$work/m1" || { cat "$work/m1"; echo "demo: mp-dqn: no '$line'" >&2; exit 1; }
done
grep -q "event=improve updates=600 .* version=13 .* margin_weight=0.970 " "$work/m1" || { cat "$work/m1"; echo "demo: mp-dqn version or margin" >&2; exit 1; }
cmp -s "$work/a" "$work/m1" && { echo "demo: --algo mp-dqn changed nothing" >&2; exit 1; }
"$demo" "${args[@]}" --algo mp-dqn --q-margin 1 --from-scratch | strip > "$work/mf"
grep -q "policy=fresh_actor" "$work/mf" || { cat "$work/mf"; echo "demo: mp-dqn: no fresh actor" >&2; exit 1; }
grep -q "event=improve updates=600 .* margin_weight=0.000 " "$work/mf" || { cat "$work/mf"; echo "demo: mp-dqn margin from scratch" >&2; exit 1; }
# A binned goal-frame kick tower with critic-chosen bins against the keeper: the same lines twice,
# the bins' counts reported; a negative weight refused.
# (A mimic that kicks needs more teacher trials and epochs than the tiny runs above.)
bins=(--bc-trials 300 --bc-epochs 12 --eval-trials 30 --pretrain-trials 6 --pretrain-updates 100
      --updates 600 --eval-every 300 --publish-every 50 --seed 4 --task keeper --network kick-tower
      --kick-direction-bins 12 --kick-power-bins 4 --kick-direction-frame goal --bin-q-weight 0.5
      --bin-q-margin 0.001)
"$demo" "${bins[@]}" | strip > "$work/q1"
"$demo" "${bins[@]}" | strip > "$work/q2"
cmp "$work/q1" "$work/q2" || { diff "$work/q1" "$work/q2" | head -20; echo "demo: bin-q not deterministic" >&2; exit 1; }
grep -qE "event=improve updates=600 .* bin_q_kicks=[1-9][0-9]* bin_q_differ_rate=[01].[0-9]* bin_q_applied_rate=(0.[0-9]*[1-9]|1.0000)" "$work/q1" ||
  { cat "$work/q1"; echo "demo: no bin-q counts" >&2; exit 1; }
if "$demo" --bin-q-weight -1 > "$work/c" 2>&1; then echo "demo: --bin-q-weight -1 accepted" >&2; exit 1; fi
grep -q -- "--bin-q-weight, --bin-q-margin and --bin-q-top-k must be >= 0" "$work/c" || { cat "$work/c"; exit 1; }
if "$demo" --algo p-dqn > "$work/c" 2>&1; then echo "demo: --algo p-dqn accepted" >&2; exit 1; fi
if "$demo" --task 2v2 > "$work/c" 2>&1; then echo "demo: --task 2v2 accepted" >&2; exit 1; fi
# A bad reward is refused by name.
if "$demo" --reward dense > "$work/c" 2>&1; then echo "demo: --reward dense accepted" >&2; exit 1; fi
grep -q "shaped or sparse" "$work/c" || { cat "$work/c"; exit 1; }
echo "demo: deterministic, every stage reported"
