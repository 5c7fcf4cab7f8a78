# Capture agents in the background, for tests/app/cli_test.sh and bench/three_agents.sh (sourced;
# they set $bin, the breathcam binary, and $dir, a scratch folder, and stop their jobs at exit).
# start_agent NAME SOURCE [FLAGS…]: runs `capture SOURCE FLAGS…` on a free loopback port (on
# $at_port when set), its output in $dir/agent-NAME.txt; sets $pid_NAME, and $port_NAME once bound.
start_agent() {
  local name=$1
  shift
  "$bin" capture "$@" --publish "tcp://127.0.0.1:${at_port:-*}" > "$dir/agent-$name.txt" 2>&1 &
  eval "pid_$name=$!"
  local p=""
  for _ in $(seq 100); do
    p=$(sed -n 's|.* on tcp://127.0.0.1:\([0-9]*\)$|\1|p' "$dir/agent-$name.txt")
    [ -n "$p" ] && break
    sleep 0.1
  done
  eval "port_$name=$p"
}
