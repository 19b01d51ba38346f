#!/usr/bin/env bash
# Every binary's command line, as a careless operator meets it: --version prints the project's
# version and exits 0, --help exits 0, and a misspelt flag, a missing --config file or a config key
# that is no option exits 2 with a message naming it (docs/SERVICE.md), where CLI11's own codes were
# 109, 103 and silence. A config file that is right is honoured.
#
# Usage: tests/deploy/command_line_test.sh BUILD_DIR VERSION     (from the repository root)
set -euo pipefail
build="$1"
version="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect CODE PATTERN CMD...: CMD exits CODE and its output (both streams) matches PATTERN.
expect() {
  local code="$1" pattern="$2" rc=0; shift 2
  "$@" >"$work/out" 2>&1 || rc=$?
  [[ $rc -eq $code ]] || fail "'$*' exited $rc, not $code: $(head -c 400 "$work/out")"
  grep -qE -- "$pattern" "$work/out" || fail "'$*' did not say /$pattern/: $(head -c 400 "$work/out")"
}

printf 'hiden = "64"\n' >"$work/misspelt.toml"
for b in learner/mimic-learner actor/mimic-actor actor/mimic-replay evaluator/mimic-evaluator \
         common/transport/keygen/mimic-keygen sim/server/mimic-server hfo/mimic-hfo-trainer hfo/mimic-hfo-npc; do
  bin="$build/$b"
  [[ -x "$bin" ]] || fail "$bin is not built"
  expect 0 "^mimic $version\$" "$bin" --version
  expect 0 "sage|OPTIONS|Options" "$bin" --help
  required=()
  [[ "$b" == learner/mimic-learner ]] && required=(--dir "$work/learner")
  [[ "$b" == actor/mimic-replay ]] && required=(--file "$work/recording")
  expect 2 "polcy" "$bin" "${required[@]}" --polcy x
  # mimic-server's --config is rcssserver's own format; mimic-keygen takes no config.
  [[ "$b" == sim/server/mimic-server || "$b" == */mimic-keygen ]] && continue
  expect 2 "$work/absent.toml" "$bin" --config "$work/absent.toml"
  expect 2 "--config $work/misspelt.toml: unknown key 'hiden'" "$bin" --config "$work/misspelt.toml"
done
# mimic-server: a setting it does not know is refused by name.
expect 2 "server::frobnicate" "$build/sim/server/mimic-server" server::frobnicate=1

# A config file that is right is read: the evaluator plays the 3 trials it says, from seed 9.
printf 'once = true\npolicy = "stochastic"\ntask = "empty-goal"\ntrials = 3\nseed = 9\n' >"$work/ok.toml"
expect 0 "trials=3 " "$build/evaluator/mimic-evaluator" --config "$work/ok.toml"
# mimic-evaluator --once shows its progress on a terminal (script(1) gives it one), and stays
# quiet on stderr in a pipe or a log.
if command -v script >/dev/null; then
  script -qec "$build/evaluator/mimic-evaluator --once --policy stochastic --trials 40 --seed 2" \
    /dev/null >"$work/tty.out" 2>&1 || fail "evaluator under script(1) failed: $(cat "$work/tty.out")"
  grep -q "40/40 trials  goals" "$work/tty.out" || fail "no progress line on a terminal: $(cat "$work/tty.out")"
  "$build/evaluator/mimic-evaluator" --once --policy stochastic --trials 40 --seed 2 \
    >"$work/pipe.out" 2>"$work/pipe.err"
  [[ ! -s "$work/pipe.err" ]] || fail "progress written to a pipe: $(cat "$work/pipe.err")"
  grep -q "trials=40 " "$work/pipe.out" || fail "no summary line in a pipe"
fi
echo "command lines ok"
