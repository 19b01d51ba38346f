#!/usr/bin/env bash
# Server benchmark (issue 2, b): mimic-server in synch mode with fullstate on, one player and a
# trainer answering each (think) at once over loopback. Prints cycles per second.
#   bench/server/run.sh [BUILD_DIR] [SECONDS] [PEER_SERVER_BINARY]   (env MIMIC_SERVER_FLAGS: extra flags;
#   CLIENT_ARGS="PLAYERS VERSION": more players, another protocol version, e.g. "22 19";
#   FULLSTATE=false: the players get no fullstate, as sensor-driven clients play)
# With PEER_SERVER_BINARY (e.g. a locally built rcssserver 19.0.0), the same client measures it in
# the same run, with the same arguments.
set -euo pipefail
build="${1:-build}"
seconds="${2:-10}"
peer="${3:-}"
fs="${FULLSTATE:-true}"
args=(server::synch_mode=true server::coach_w_referee=true server::fullstate_l=$fs server::fullstate_r=$fs
      server::player_rand=0 server::ball_rand=0 server::kick_rand=0
      server::game_logging=false server::text_logging=false)

measure() {  # measure NAME BINARY PORT
  local name="$1" bin="$2" port="$3"
  # shellcheck disable=SC2086
  $bin "${args[@]}" server::port="$port" server::coach_port="$((port + 1))" \
      server::olcoach_port="$((port + 2))" >/dev/null 2>&1 &
  local pid=$!
  sleep 1
  printf '%s ' "$name"
  # shellcheck disable=SC2086
  "$build/bench/server/synch_client" 127.0.0.1 "$port" "$((port + 1))" "$seconds" ${CLIENT_ARGS:-} || echo "failed"
  kill "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
# shellcheck disable=SC2086
measure mimic-server "$build/sim/server/mimic-server ${MIMIC_SERVER_FLAGS:-}" 17100
if [[ -n "$peer" ]]; then
  measure peer "$peer" 17200
fi
