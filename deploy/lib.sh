# Shared by tests/run.sh, deploy/run-local.sh and deploy/reproduce.sh: install missing Debian
# packages, configure, build.
# Sourced, not run.

mimic_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# mimic_install_packages FILE...: apt-get installs every listed package that is not installed.
# A line "a|b" is satisfied by either package; when neither is installed, a is.
mimic_install_packages() {
  local wanted=() missing=() p alt found alts
  for f in "$@"; do
    while read -r p; do
      [[ -z "$p" || "$p" == \#* ]] && continue
      wanted+=("$p")
    done <"$f"
  done
  for p in "${wanted[@]}"; do
    IFS='|' read -ra alts <<<"$p"
    found=0
    for alt in "${alts[@]}"; do
      if dpkg-query -W -f='${Status}' "$alt" 2>/dev/null | grep -q "install ok installed"; then
        found=1
        break
      fi
    done
    (( found )) || missing+=("${alts[0]}")
  done
  [[ ${#missing[@]} -eq 0 ]] && return 0
  echo "mimic: installing missing Debian packages: ${missing[*]}"
  local sudo=""
  if [[ $(id -u) -ne 0 ]]; then
    if command -v sudo >/dev/null; then sudo="sudo"; else
      echo "mimic: not root and no sudo; install these first: ${missing[*]}" >&2
      return 1
    fi
  fi
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# mimic_build BUILD_DIR [cmake args...]: configure (once) and build Release.
mimic_build() {
  local dir="$1"; shift
  cmake -S "$mimic_root" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  cmake --build "$dir" -j "$(nproc)"
}

# mimic_build_daemons BUILD_DIR: mimic_build, but a folder configured for the first time leaves the
# tests and benchmarks out (tests/run.sh turns them on in the same folder later).
mimic_build_daemons() {
  local dir="$1" extra=()
  [[ -f "$dir/CMakeCache.txt" ]] || extra=(-DMIMIC_BUILD_TESTS=OFF -DMIMIC_BUILD_BENCHMARKS=OFF)
  mimic_build "$dir" "${extra[@]}"
}

# mimic_require_free_ports NAME PORT...: exits 1 (the message names NAME, the port and the fix)
# when anything listens on one of the ports on 127.0.0.1.
mimic_require_free_ports() {
  local name="$1" p
  shift
  for p in "$@"; do
    if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$name: port $p on 127.0.0.1 is in use; choose others with --base-port" >&2
      exit 1
    fi
  done
}

# mimic_find_daemons NAME BUILD_DIR: sets learner_bin, actor_bin and evaluator_bin to the daemons
# in BUILD_DIR; exits 1 (the message names NAME and the missing binary) when one is not built.
mimic_find_daemons() {
  local name="$1" dir="$2" b
  learner_bin="$dir/learner/mimic-learner"
  actor_bin="$dir/actor/mimic-actor"
  evaluator_bin="$dir/evaluator/mimic-evaluator"
  for b in "$learner_bin" "$actor_bin" "$evaluator_bin"; do
    [[ -x "$b" ]] || { echo "$name: $b is missing; build first (or drop --no-build)" >&2; exit 1; }
  done
}

# Daemons a script starts go into mimic_pids (mimic_pids+=("$!")). mimic_stop_daemons stops them
# (SIGTERM, then waits for each) and empties the list; mimic_stop_daemons_on_exit NAME also does so
# when the script exits, and on SIGINT (exit 130) and SIGTERM (exit 143) with a line saying so.
mimic_pids=()
mimic_stop_daemons() {
  local p
  for p in "${mimic_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${mimic_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  mimic_pids=()
}
mimic_stop_daemons_on_exit() {
  # shellcheck disable=SC2064  # NAME is meant to be expanded now
  trap "echo '$1: interrupted; stopping the daemons'; mimic_stop_daemons; exit 130" INT
  # shellcheck disable=SC2064
  trap "echo '$1: terminated; stopping the daemons'; mimic_stop_daemons; exit 143" TERM
  trap mimic_stop_daemons EXIT
}
