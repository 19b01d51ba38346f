# Sourced by the deploy tests. free_ports N: prints the first of N consecutive ports on 127.0.0.1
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
