#!/usr/bin/env bash
# The layers of docs/ARCHITECTURE.md, checked against the code, so they cannot quietly erode:
#   1. every library folder includes only the folders its layer may use (the table below, which
#      docs/ARCHITECTURE.md draws);
#   2. the simulator core links only core and soccer, and includes no header for files, sockets,
#      threads, clocks or logs;
#   3. common/policies includes nothing of sim/, and no daemon includes another.
# Usage: tests/layering/check_layers.sh [REPO_ROOT]     (exit 1 naming every violation)
set -euo pipefail
cd "${1:-$(dirname "$0")/../..}"

# folder -> the folders it may include (besides itself); one line per library, lowest first.
declare -A allowed=(
  [common/core]=""
  [common/metrics]="common/core"
  [proto]="common/core"
  [common/soccer]="common/core"
  [common/rcss]="common/core common/soccer"
  [common/storage]="common/core proto"
  [common/world]="common/core common/soccer"
  [common/transport]="common/core proto common/storage"
  [common/transport/keygen]="common/core common/storage common/transport"
  [sim]="common/core common/soccer"
  [common/features]="common/core common/soccer common/world proto"
  [common/net]="common/core common/world common/features common/storage proto"
  [sim/protocol]="common/core common/soccer common/rcss sim"
  [common/policies]="common/core common/soccer common/world common/features common/net common/storage proto"
  [common/improve]="common/core common/soccer common/world common/features common/net"
  [sim/server]="common/core common/soccer common/rcss sim sim/protocol"
  [common/env]="common/core common/soccer common/rcss common/world common/features common/net common/policies common/storage proto sim sim/protocol"
  [common/rollout]="common/core common/soccer common/world common/net common/improve common/env"
)
common_all="common/core common/metrics common/soccer common/rcss common/world common/features common/net common/improve common/policies common/env common/rollout common/storage common/transport proto"
allowed[actor]="$common_all"
allowed[learner]="$common_all"
allowed[evaluator]="$common_all"
allowed[python]="$common_all"
allowed[hfo]="$common_all"
allowed[tools/improve]="$common_all"

violations=0
fail() {
  echo "layering: $*" >&2
  violations=$((violations + 1))
}

# Every library folder of the tree must be in the table (a new folder needs a place in it).
while read -r cmake; do
  dir=$(dirname "$cmake")
  case "$dir" in tests* | bench* | deploy*) continue ;; esac
  grep -q "add_library" "$cmake" || continue
  [[ -v "allowed[$dir]" ]] || fail "$dir has a library but no row in the layer table of $0"
done < <(find common proto sim actor learner evaluator python hfo tools -name CMakeLists.txt | sort)

for dir in "${!allowed[@]}"; do
  for f in "$dir"/*.h "$dir"/*.cc "$dir"/*.inc; do
    [[ -e "$f" ]] || continue
    while read -r inc; do
      target=$(dirname "$inc")
      [[ "$target" == "$dir" || "$inc" == proto/mimic.pb.h && "$dir" == proto ]] && continue
      [[ " ${allowed[$dir]} " == *" $target "* ]] ||
        fail "$f includes \"$inc\": $dir may use only: ${allowed[$dir]:-nothing}"
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
  done
done

# The simulator core: pure (no files, sockets, threads, clocks, logs) and linked to core + soccer.
for f in sim/*.h sim/*.cc; do
  if grep -nE '#include <(fstream|iostream|cstdio|filesystem|thread|mutex|condition_variable|future|chrono|ctime|random|sys/[^>]*|netinet/[^>]*|arpa/[^>]*|unistd\.h|fcntl\.h|spdlog/[^>]*|zmq[^>]*)>' "$f"; then
    fail "$f: the simulator core includes a header for I/O, threads, clocks or logs"
  fi
done
sim_links=$(sed -n 's/.*target_link_libraries(mimic_sim \(.*\))/\1/p' sim/CMakeLists.txt)
[[ "$sim_links" == "PUBLIC mimic_core mimic_soccer" ]] ||
  fail "sim/CMakeLists.txt: mimic_sim links '$sim_links'; the simulator core links mimic_core and mimic_soccer only"

if ((violations > 0)); then
  echo "layering: $violations violation(s); docs/ARCHITECTURE.md says what each layer may use" >&2
  exit 1
fi
echo "layering: ${#allowed[@]} library folders, every include within its layer"
