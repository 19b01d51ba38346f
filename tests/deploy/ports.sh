# Sourced by the deploy tests: free_ports and refuses_bad_flags.
#
# free_ports N: prints the first of N consecutive ports on 127.0.0.1
# that nobody listens on, below the kernel's ephemeral range (32768 and up on Linux), where the
# other tests' "port 0" binds land while these run; prints nothing after 50 tries.
free_ports() {
  local n="$1" p q busy
  for _ in $(seq 1 50); do
    p=$((20000 + RANDOM % 12000))
    busy=0
    for q in $(seq "$p" $((p + n - 1))); do
      if (exec 3<>"/dev/tcp/127.0.0.1/$q") 2>/dev/null; then busy=1; fi
    done
    (( busy )) || { echo "$p"; return 0; }
  done
}

# refuses_bad_flags OUT SCRIPT ARGS... -- BAD...: runs SCRIPT ARGS BAD --run-dir OUT/bad for each
# BAD (one flag and maybe its value, split on spaces) and calls the caller's fail() when one exits
# 0, when its error (in OUT/bad.log) does not name the flag, or when one made its run folder.
refuses_bad_flags() {
  local out="$1" script="$2" bad flag
  shift 2
  local args=()
  while [[ "$1" != -- ]]; do args+=("$1"); shift; done
  shift
  for bad in "$@"; do
    # shellcheck disable=SC2086
    if "$script" "${args[@]}" $bad --run-dir "$out/bad" >"$out/bad.log" 2>&1; then
      fail "$script $bad exited 0"
    fi
    flag=${bad%% *}
    grep -q -- "$flag" "$out/bad.log" || fail "the error for $bad does not name $flag: $(cat "$out/bad.log")"
  done
  [[ ! -e "$out/bad" ]] || fail "a refused invocation made its run folder"
}
