#!/usr/bin/env bash
# deploy/systemd's units, as the .deb installs them: each runs its daemon from /usr/bin with
# --config /etc/mimic/<daemon>.toml (the actor template with --actor-id %i) as the mimic user,
# with Restart=on-failure, KillSignal=SIGTERM, a stop timeout long enough for a checkpoint and the
# sandbox the brief asks for; the state folders the example configs name are the units'
# StateDirectory=. Then `systemd-analyze verify` over a root folder holding the units, this
# system's own units (the targets they name) and this build's binaries in /usr/bin, so ExecStart=
# is checked against real executables; and `systemd-analyze security --offline` rates each sandbox
# at 2.0 or better. Without systemd-analyze (or where it cannot verify: checked with a unit whose
# binary is missing) that part is skipped: exit 77 after the static checks passed.
#
# Usage: tests/packaging/systemd_test.sh BUILD_DIR     (from the repository root)
set -euo pipefail
build="$1"
root="$(cd "$(dirname "$0")/../.." && pwd)"
units="$root/deploy/systemd"
configs="$root/deploy/etc/mimic"
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# value UNIT KEY: the values of KEY= in UNIT, one a line.
value() { sed -n "s/^$2=//p" "$1"; }

# check_unit FILE DAEMON EXEC MIN_STOP_S: the static checks of one unit.
check_unit() {
  local unit="$units/$1" daemon="$2" exec="$3" min_stop="$4" key want stop
  [[ -f "$unit" ]] || fail "$unit is missing"
  [[ "$(value "$unit" ExecStart)" == "$exec" ]] ||
    fail "$1: ExecStart=$(value "$unit" ExecStart), not $exec"
  [[ -f "$configs/$daemon.toml" ]] || fail "$1 reads /etc/mimic/$daemon.toml, but deploy/etc/mimic has none"
  for want in User=mimic Group=mimic Restart=on-failure KillSignal=SIGTERM NoNewPrivileges=yes \
              ProtectSystem=strict ProtectHome=yes PrivateTmp=yes ReadWritePaths=/var/lib/mimic \
              RestartPreventExitStatus=2 WantedBy=multi-user.target; do
    key=${want%%=*}
    grep -qx -- "$want" "$unit" || fail "$1: no $want (has: $(value "$unit" "$key" | tr '\n' ' '))"
  done
  value "$unit" StateDirectory | tr ' ' '\n' | grep -qx mimic || fail "$1: StateDirectory= lacks mimic"
  stop=$(value "$unit" TimeoutStopSec)
  if ! [[ "$stop" =~ ^[0-9]+$ ]] || (( stop < min_stop )); then
    fail "$1: TimeoutStopSec=$stop; at least $min_stop s for a clean stop"
  fi
}
check_unit mimic-learner.service learner "/usr/bin/mimic-learner --config /etc/mimic/learner.toml" 120
check_unit mimic-actor@.service actor "/usr/bin/mimic-actor --config /etc/mimic/actor.toml --actor-id %i" 10
check_unit mimic-evaluator.service evaluator "/usr/bin/mimic-evaluator --config /etc/mimic/evaluator.toml" 30

# The state folders of the example configs are StateDirectory= entries of their units, so systemd
# creates them, owned by mimic, and the sandbox lets the daemons write there.
state_dir_of() {
  local unit="$units/$1" key="$2" toml="$configs/$3" dir
  dir=$(sed -n "s/^$key *= *\"\(.*\)\"/\1/p" "$toml")
  [[ "$dir" == /var/lib/mimic/* ]] || fail "$3: $key = \"$dir\" is not under /var/lib/mimic"
  value "$unit" StateDirectory | tr ' ' '\n' | grep -qx "${dir#/var/lib/}" ||
    fail "$1: StateDirectory=$(value "$unit" StateDirectory) does not create $3's $key $dir"
}
state_dir_of mimic-learner.service dir learner.toml
state_dir_of mimic-evaluator.service out evaluator.toml
# The actor's id comes from the instance name alone.
! grep -qE '^ *actor-id *=' "$configs/actor.toml" ||
  fail "deploy/etc/mimic/actor.toml sets actor-id: every mimic-actor@N would override it"
echo "units: static checks ok"

if ! command -v systemd-analyze >/dev/null; then
  echo "SKIP: no systemd-analyze (apt-get install systemd): units not verified"
  exit 77
fi
# A root folder: this system's units (sysinit.target, network-online.target, ...), ours, and the
# build's binaries where ExecStart= names them.
sysroot="$work/root"
mkdir -p "$sysroot/usr/lib/systemd/system" "$sysroot/usr/bin"
for d in /usr/lib/systemd/system /lib/systemd/system; do
  [[ -d "$d" ]] && cp -a "$d/." "$sysroot/usr/lib/systemd/system/"
done
cp "$units"/*.service "$sysroot/usr/lib/systemd/system/"
for b in learner/mimic-learner actor/mimic-actor evaluator/mimic-evaluator; do
  [[ -x "$build/$b" ]] || fail "$build/$b is not built"
  cp "$build/$b" "$sysroot/usr/bin/"
done
verify() { systemd-analyze verify --man=no --root="$sysroot" "$@" >"$work/verify.log" 2>&1; }

# Does verify work here? A unit whose binary is missing must fail it.
printf '[Service]\nExecStart=/usr/bin/mimic-absent\n' >"$sysroot/usr/lib/systemd/system/mimic-selftest.service"
if verify mimic-selftest.service; then
  echo "SKIP: systemd-analyze verify passes a unit whose binary is missing here; units not verified"
  exit 77
fi
grep -q "mimic-absent" "$work/verify.log" || {
  echo "SKIP: systemd-analyze verify cannot load units here: $(head -c 600 "$work/verify.log")"
  exit 77
}
rm "$sysroot/usr/lib/systemd/system/mimic-selftest.service"

instances=(mimic-learner.service mimic-actor@1.service mimic-evaluator.service)
verify "${instances[@]}" || fail "systemd-analyze verify: $(cat "$work/verify.log")"
# verify exits 0 on unknown keys and bad values (it only warns): any line about our units fails.
if grep -q "mimic-" "$work/verify.log"; then
  fail "systemd-analyze verify warned: $(cat "$work/verify.log")"
fi
echo "units: systemd-analyze verify ok"

if systemd-analyze security --help 2>&1 | grep -q -- "--offline"; then
  systemd-analyze security --offline=yes --root="$sysroot" --threshold=20 "${instances[@]}" \
    >"$work/security.log" 2>&1 ||
    fail "systemd-analyze security rates a unit above 2.0: $(grep Overall "$work/security.log")"
  grep "Overall exposure" "$work/security.log" | sed 's/^→ */units: /'
else
  echo "units: this systemd-analyze has no security --offline; sandbox not rated"
fi
echo "systemd units ok"
