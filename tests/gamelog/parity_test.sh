#!/usr/bin/env bash
# mimic-server's game log (.rcg, versions 6 and 5), text log (.rcl) and monitor stream against what
# a real rcssserver 19.0.0 wrote for the same noise-free scenario (tests/data/rcss19/gamelog/,
# recorded with tests/gamelog/scenario.py; its README has the command). The scenario drives a
# trainer, a player and a goalie in synch mode through kicks, a tackle, a failed catch, a goal,
# a kick-in, view and attention changes and a (bye), then stops the server with SIGINT, which
# closes and renames the logs.
# Usage: tests/gamelog/parity_test.sh MIMIC_SERVER
set -euo pipefail
server="$1"
here="$(cd "$(dirname "$0")" && pwd)"
data="$here/../data/rcss19/gamelog"
source "$here/../deploy/ports.sh"
py=/usr/bin/python3
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

# rcssserver's player-type seed of a reference log, so mimic-server draws the same types.
type_seed() { zcat "$1" | grep -a -o '(random_seed [0-9]*)' | head -1 | tr -dc 0-9; }

run_scenario() {  # NAME [server args...]: the scenario against mimic-server, logs in $out/NAME
  local name="$1"; shift
  local port; port="$(free_ports 3)"
  [[ -n "$port" ]] || { fail "no free ports"; return 1; }
  mkdir -p "$out/$name/logs"
  "$server" server::synch_mode=true server::coach_w_referee=true server::player_rand=0 \
    server::ball_rand=0 server::kick_rand=0 server::wind_rand=0 player::allow_mult_default_type=true \
    server::fullstate_l=true \
    server::fullstate_r=true server::game_logging=true server::text_logging=true \
    server::game_log_dir="$out/$name/logs" server::text_log_dir="$out/$name/logs" \
    server::port="$port" server::coach_port=$((port + 1)) server::olcoach_port=$((port + 2)) \
    "$@" >"$out/$name/server.log" 2>&1 &
  local pid=$!
  for _ in $(seq 1 100); do grep -q "event=start " "$out/$name/server.log" && break; sleep 0.05; done
  if ! "$py" "$here/scenario.py" --port "$port" --coach-port $((port + 1)) --outdir "$out/$name" \
      --server-pid "$pid" --monitor "5:$out/$name/monitor5.txt" >"$out/$name/scenario.log" 2>&1; then
    fail "$name: the scenario failed: $(tail -3 "$out/$name/scenario.log")"
  fi
  wait "$pid" || fail "$name: mimic-server exited $?"
}

run_scenario v6 player::random_seed="$(type_seed "$data/scenario_v6.rcg.gz")"
rcg=("$out"/v6/logs/*.rcg)
rcl=("$out"/v6/logs/*.rcl)
# rcssserver's naming: the start time, then the teams and their scores.
[[ "$(basename "${rcg[0]}")" =~ ^[0-9]{14}-A_1-vs-B_0\.rcg$ ]] || fail "v6: game log named ${rcg[*]}"
[[ "$(basename "${rcl[0]}")" =~ ^[0-9]{14}-A_1-vs-B_0\.rcl$ ]] || fail "v6: text log named ${rcl[*]}"
"$py" "$here/compare_logs.py" "$data/scenario_v6.rcg.gz" "${rcg[0]}" "$data/scenario_v6.rcl.gz" "${rcl[0]}" ||
  fail "v6: the logs differ from rcssserver's"
"$py" "$here/compare_logs.py" --monitor "$data/scenario_v6_monitor5.txt.gz" "$out/v6/monitor5.txt" ||
  fail "v6: the monitor stream differs from rcssserver's"

# The comparison bites: one player's x moved by 0.001 in one show is a mismatch.
sed '0,/^(show 30 /s/((l 1) 0 0x1 \([0-9.-]*\)/((l 1) 0 0x1 \1111/' "${rcg[0]}" >"$out/doctored.rcg"
if cmp -s "${rcg[0]}" "$out/doctored.rcg" ||
   "$py" "$here/compare_logs.py" "$data/scenario_v6.rcg.gz" "$out/doctored.rcg" >/dev/null; then
  fail "compare_logs.py did not notice a doctored show"
fi

run_scenario v5 server::game_log_version=5 player::random_seed="$(type_seed "$data/scenario_v5.rcg.gz")"
rcg=("$out"/v5/logs/*.rcg)
rcl=("$out"/v5/logs/*.rcl)
"$py" "$here/compare_logs.py" "$data/scenario_v5.rcg.gz" "${rcg[0]}" "$data/scenario_v5.rcl.gz" "${rcl[0]}" ||
  fail "v5: the logs differ from rcssserver's"

# Fixed names are kept (no rename), as rcssserver's game_log_fixed.
run_scenario fixed server::game_log_fixed=true server::text_log_fixed=true \
  server::game_log_fixed_name=match
[[ -f "$out/fixed/logs/match.rcg" && -f "$out/fixed/logs/rcssserver.rcl" ]] ||
  fail "fixed: $(ls "$out/fixed/logs")"

if ((failures > 0)); then
  echo "gamelog parity: $failures failure(s)" >&2
  exit 1
fi
echo "gamelog parity: v6 and v5 logs, the text log and the monitor stream match rcssserver 19.0.0"
