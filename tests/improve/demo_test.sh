#!/usr/bin/env bash
# mimic-improve-demo on a tiny run, twice with the same seed: both runs print the same lines (the
# wall times aside), and every stage reports (tests/improve/CMakeLists.txt: improve.demo).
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
# A bad reward is refused by name.
if "$demo" --reward dense > "$work/c" 2>&1; then echo "demo: --reward dense accepted" >&2; exit 1; fi
grep -q "shaped or sparse" "$work/c" || { cat "$work/c"; exit 1; }
echo "demo: deterministic, every stage reported"
