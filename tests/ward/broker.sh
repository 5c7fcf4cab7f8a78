# A Mosquitto broker of the test's own, for the ward's script tests (sourced).
# broker_init DIR: a config in DIR (a free loopback port, persistence in DIR);
# broker_start / broker_stop (SIGTERM: it saves its sessions) as often as
# needed on that port; broker_cleanup (from the caller's EXIT trap) kills it.
broker_pid=
broker_init() {
  broker_dir=$1
  mkdir -p "$broker_dir/db"
  broker_port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  {
    echo "listener $broker_port 127.0.0.1"
    echo "allow_anonymous true"
    echo "persistence true"
    echo "persistence_location $broker_dir/db/"
    # As root, mosquitto would drop to the user "mosquitto", who cannot write here.
    [ "$(id -u)" -eq 0 ] && echo "user root"
  } > "$broker_dir/mosquitto.conf"
}
broker_start() {
  # Debian puts it in /usr/sbin, which a user's PATH may lack.
  local m=/usr/sbin/mosquitto
  [ -x "$m" ] || m=mosquitto
  "$m" -c "$broker_dir/mosquitto.conf" >> "$broker_dir/broker.log" 2>&1 &
  broker_pid=$!
  local i
  for i in $(seq 100); do
    (exec 3<>"/dev/tcp/127.0.0.1/$broker_port") 2>/dev/null && return 0
    kill -0 "$broker_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "broker did not start:"; tail -5 "$broker_dir/broker.log"
  return 1
}
broker_stop() {
  [ -n "$broker_pid" ] || return 0
  kill "$broker_pid" 2>/dev/null
  wait "$broker_pid" 2>/dev/null
  broker_pid=
}
broker_cleanup() {
  [ -n "$broker_pid" ] && kill -9 "$broker_pid" 2>/dev/null
  broker_pid=
}
# wait_for FILE PATTERN [SECONDS]: true once a line of FILE matches (grep -E);
# the deadline (default 60 s) only turns a lost message into a failure.
wait_for() {
  local file=$1 pattern=$2 deadline=${3:-60} i
  for i in $(seq $((deadline * 10))); do
    grep -q -E -- "$pattern" "$file" 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}
