#!/usr/bin/env bash
# deploy/k8s renders with kustomize (`kubectl kustomize`, the base and the example overlay) into
# objects that fit the daemons: tests/packaging/check_k8s.py checks the Service ports against
# the learner's default ports (from its --help), the state volume against its --dir, the actors'
# and evaluator's endpoints against the Service's name, the Secret's files against every CURVE
# flag, ... The CURVE keys the secretGenerator reads are written by this build's mimic-keygen into
# a copy of deploy/k8s. Skipped (77) without kubectl; Debian 12's kubernetes-client is enough.
#
# Usage: tests/packaging/k8s_test.sh BUILD_DIR VERSION     (from the repository root;
#                                                          KUBECTL=... picks another kubectl)
set -euo pipefail
build="$1"
version="$2"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
kubectl="${KUBECTL:-kubectl}"
fail() { echo "FAIL: $*" >&2; exit 1; }

if ! command -v "$kubectl" >/dev/null; then
  echo "SKIP: no $kubectl (apt-get install kubernetes-client)"
  exit 77
fi
python3 -c 'import yaml, tomllib' 2>/dev/null ||
  fail "python3 with yaml and tomllib is needed (apt-get install python3-yaml; Python 3.11+)"
keygen="$build/common/transport/keygen/mimic-keygen"
learner="$build/learner/mimic-learner"
for b in "$keygen" "$learner"; do [[ -x "$b" ]] || fail "$b is not built"; done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$root/deploy/k8s" "$work/k8s"
rm -rf "$work/k8s/base/keys"
"$keygen" --dir "$work/k8s/base/keys" learner actor evaluator >"$work/keygen.log" 2>&1 ||
  fail "mimic-keygen failed: $(cat "$work/keygen.log")"
"$learner" --help >"$work/learner-help.txt" || fail "mimic-learner --help failed"
echo "kubectl: $("$kubectl" version --client 2>/dev/null | head -n 1)"

# render NAME DIR: kubectl kustomize DIR into $work/NAME.yaml.
render() {
  "$kubectl" kustomize "$work/k8s/$2" >"$work/$1.yaml" 2>"$work/$1.err" ||
    fail "kubectl kustomize deploy/k8s/$2 failed: $(cat "$work/$1.err")"
}
render base base
python3 "$here/check_k8s.py" "$work/base.yaml" "$work/learner-help.txt" "$version" --actors 4 ||
  fail "deploy/k8s/base: see the check_k8s lines above"
render overlay overlays/example
python3 "$here/check_k8s.py" "$work/overlay.yaml" "$work/learner-help.txt" "$version" \
  --namespace mimic --actors 8 || fail "deploy/k8s/overlays/example: see the check_k8s lines above"

# Without the keys the render fails, naming the missing file (what docs/DEPLOY.md says to run).
rm -rf "$work/k8s/base/keys"
if "$kubectl" kustomize "$work/k8s/base" >/dev/null 2>"$work/nokeys.err"; then
  fail "kubectl kustomize rendered the base without its keys/"
fi
grep -q "keys" "$work/nokeys.err" ||
  fail "the error without keys/ does not name them: $(cat "$work/nokeys.err")"
echo "k8s manifests ok"
