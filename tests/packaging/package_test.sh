#!/usr/bin/env bash
# The Debian package (cmake/Install.cmake): `cpack -G DEB` over this build makes one
# mimic_VERSION_ARCH.deb whose control says mimic, the project's version and its runtime
# libraries, which holds the eight binaries (and the mimic-hfo launcher) in /usr/bin (those of folders left out with
# MIMIC_SKIP_DIRS excepted), the three systemd units, the example configs in /etc/mimic marked as
# conffiles and the docs; its binaries run (--version) and its units and configs are deploy/'s.
# The postinst is run twice against stand-ins for getent, addgroup and adduser: the first run
# creates the mimic system user and group, the second changes nothing.
#
# Usage: tests/packaging/package_test.sh BUILD_DIR VERSION     (from the repository root)
set -euo pipefail
build="$(cd "$1" && pwd)"
version="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
fail() { echo "FAIL: $*" >&2; exit 1; }
for tool in cpack dpkg-deb; do
  command -v "$tool" >/dev/null || { echo "SKIP: no $tool (apt-get install cmake dpkg)"; exit 77; }
done
[[ -f "$build/CPackConfig.cmake" ]] || fail "$build/CPackConfig.cmake is missing: is cmake/Install.cmake included?"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The binaries the package must hold: all eight but those of skipped folders.
skip=$(sed -n 's/^MIMIC_SKIP_DIRS:[A-Z]*=//p' "$build/CMakeCache.txt")
declare -A folder_of=([mimic-learner]=learner [mimic-actor]=actor [mimic-replay]=actor
                      [mimic-evaluator]=evaluator [mimic-server]=sim/server
                      [mimic-keygen]=common/transport/keygen [mimic-hfo-trainer]=hfo
                      [mimic-hfo-npc]=hfo)
binaries=()
for b in mimic-learner mimic-actor mimic-replay mimic-evaluator mimic-server mimic-keygen \
         mimic-hfo-trainer mimic-hfo-npc; do
  [[ ";$skip;" == *";${folder_of[$b]};"* ]] || binaries+=("$b")
done
(( ${#binaries[@]} > 0 )) || fail "MIMIC_SKIP_DIRS=$skip leaves no binary to package"

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" >"$work/cpack.log" 2>&1 ||
  fail "cpack -G DEB failed: $(tail -c 2000 "$work/cpack.log")"
shopt -s nullglob
debs=("$work/pkg"/*.deb)
(( ${#debs[@]} == 1 )) || fail "cpack made ${#debs[@]} .deb files, not one: $(ls "$work/pkg")"
deb="${debs[0]}"
arch=$(dpkg --print-architecture 2>/dev/null || echo amd64)
[[ "$(basename "$deb")" == "mimic_${version}_${arch}.deb" ]] ||
  fail "the package is $(basename "$deb"), not mimic_${version}_${arch}.deb"

# The control file.
field() { dpkg-deb -f "$deb" "$1"; }
[[ "$(field Package)" == mimic ]] || fail "Package: $(field Package), not mimic"
[[ "$(field Version)" == "$version" ]] || fail "Version: $(field Version), not $version"
[[ -n "$(field Maintainer)" ]] || fail "no Maintainer:"
[[ -n "$(field Description)" ]] || fail "no Description:"
depends=$(field Depends)
# depends_on LIB...: each LIB (a regex: libspdlog1.10 is also depended on as the name it provides,
# libspdlog1.10-fmt9) is one of the Depends: entries, maybe with a version.
depends_on() {
  local lib
  for lib in "$@"; do
    tr ',' '\n' <<<"$depends" | sed 's/^ *//; s/ *(.*//; s/ *$//' | grep -qxE -- "$lib" ||
      fail "Depends: $depends lacks $lib"
  done
}
depends_on adduser libc6 'libstdc\+\+6'
if [[ " ${binaries[*]} " == *" mimic-learner "* || " ${binaries[*]} " == *" mimic-keygen "* ]]; then
  depends_on libzmq5 libprotobuf32 'libspdlog1\.10(-fmt9)?'
fi

# The files.
dpkg-deb -c "$deb" | awk '{print $1, $NF}' >"$work/contents"
has_file() {
  grep -qE "^$2 \\./${1#/}\$" "$work/contents" ||
    fail "the package has no ${1} (mode $2): $(awk '{print $2}' "$work/contents" | tr '\n' ' ')"
}
for b in "${binaries[@]}"; do has_file "/usr/bin/$b" "-rwxr-xr-x"; done
if [[ " ${binaries[*]} " == *" mimic-hfo-trainer "* ]]; then has_file /usr/bin/mimic-hfo "-rwxr-xr-x"; fi
for u in mimic-learner.service mimic-actor@.service mimic-evaluator.service; do
  has_file "/usr/lib/systemd/system/$u" "-rw-r--r--"
done
for c in learner actor evaluator; do has_file "/etc/mimic/$c.toml" "-rw-r--r--"; done
for d in README.md DEPLOY.md SERVICE.md; do has_file "/usr/share/doc/mimic/$d" "-rw-r--r--"; done

# Control members: conffiles, and the maintainer scripts, executable.
dpkg-deb -e "$deb" "$work/control"
printf '/etc/mimic/%s.toml\n' learner actor evaluator | sort >"$work/want-conffiles"
sort "$work/control/conffiles" 2>/dev/null | diff "$work/want-conffiles" - >"$work/conffiles.diff" ||
  fail "conffiles differ from the three configs: $(cat "$work/conffiles.diff")"
for s in postinst prerm; do
  [[ -x "$work/control/$s" ]] || fail "no executable $s in the package"
  sh -n "$work/control/$s" || fail "$s does not parse"
done

# The files are deploy/'s, and the binaries run.
dpkg-deb -x "$deb" "$work/root"
for u in mimic-learner.service mimic-actor@.service mimic-evaluator.service; do
  cmp -s "$root/deploy/systemd/$u" "$work/root/usr/lib/systemd/system/$u" ||
    fail "the package's $u is not deploy/systemd/$u"
  exec_bin=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$work/root/usr/lib/systemd/system/$u")
  if [[ " ${binaries[*]} " == *" $(basename "$exec_bin") "* ]]; then
    [[ -x "$work/root$exec_bin" ]] || fail "$u runs $exec_bin, which the package lacks"
  fi
done
for c in learner actor evaluator; do
  cmp -s "$root/deploy/etc/mimic/$c.toml" "$work/root/etc/mimic/$c.toml" ||
    fail "the package's /etc/mimic/$c.toml is not deploy/etc/mimic/$c.toml"
done
for b in "${binaries[@]}"; do
  out=$("$work/root/usr/bin/$b" --version 2>&1) || fail "the packaged $b --version failed: $out"
  [[ "$out" == "mimic $version" ]] || fail "the packaged $b --version says '$out'"
done

# The Python module, where Debian's python3 looks, imports from the package's tree and plays.
module=$(awk '{print $2}' "$work/contents" | grep -E '^\./usr/lib/python3/dist-packages/mimic_hfo\..*\.so$' || true)
if [[ -f "$build/python/CMakeFiles/mimic_hfo.dir/flags.make" || -n "$module" ]]; then
  [[ -n "$module" ]] || fail "the package has no mimic_hfo module in /usr/lib/python3/dist-packages"
  said=$(PYTHONPATH="$work/root/usr/lib/python3/dist-packages" /usr/bin/python3 -c '
import mimic_hfo as h
e = h.HFOEnvironment(); e.connectToServer(); e.act(h.DASH, 50.0, 0.0)
print(h.statusToString(e.step()), e.getStateSize())' 2>&1) || fail "the packaged mimic_hfo does not import and play: $said"
  [[ "$said" == "InGame 58" ]] || fail "the packaged mimic_hfo said '$said'"
fi

# The postinst, twice, against stand-ins that keep the users and groups in $work/db and log
# every call: the first run makes the group and the user, the second nothing.
mkdir -p "$work/shim"
: >"$work/db"
: >"$work/calls"
cat >"$work/shim/getent" <<EOF
#!/bin/sh
grep -qx "\$1 \$2" "$work/db" && echo "\$2:x:999:999::/var/lib/mimic:/usr/sbin/nologin" && exit 0
exit 2
EOF
cat >"$work/shim/addgroup" <<EOF
#!/bin/sh
echo "addgroup \$*" >>"$work/calls"
for a in "\$@"; do last="\$a"; done
echo "group \$last" >>"$work/db"
EOF
cat >"$work/shim/adduser" <<EOF
#!/bin/sh
echo "adduser \$*" >>"$work/calls"
for a in "\$@"; do last="\$a"; done
echo "passwd \$last" >>"$work/db"
EOF
cat >"$work/shim/systemctl" <<EOF
#!/bin/sh
echo "systemctl \$*" >>"$work/calls"
EOF
chmod +x "$work/shim"/*
PATH="$work/shim:$PATH" sh "$work/control/postinst" configure || fail "postinst configure failed"
grep -qx "group mimic" "$work/db" || fail "postinst made no mimic group: $(cat "$work/calls")"
grep -qx "passwd mimic" "$work/db" || fail "postinst made no mimic user: $(cat "$work/calls")"
grep -E "^adduser " "$work/calls" | grep -q -- "--system" ||
  fail "postinst's adduser is not --system: $(cat "$work/calls")"
grep -E "^adduser " "$work/calls" | grep -q -- "--home /var/lib/mimic" ||
  fail "postinst's user does not live in /var/lib/mimic: $(cat "$work/calls")"
grep -E "^add(user|group) " "$work/calls" >"$work/first"
PATH="$work/shim:$PATH" sh "$work/control/postinst" configure || fail "postinst configure failed the second time"
grep -E "^add(user|group) " "$work/calls" | diff "$work/first" - >/dev/null ||
  fail "the second postinst changed users or groups: $(cat "$work/calls")"
echo "package ok: $(basename "$deb"), $(wc -l <"$work/contents") entries, binaries: ${binaries[*]}"
echo "Depends: $depends"
