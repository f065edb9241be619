#!/usr/bin/env bash
# The whole test suite, from a fresh machine:
#   1. installs what the tests need (scripts/setup-peers.sh: rclpy, rosbags, flipper_lift_msgs);
#   2. builds every target that runs a test once, in the test profile, while the network is
#      there (`cargo test --no-run --lib --bins --tests --examples`: nothing is built twice and
#      CI needs no release build; the benches, which no test runs, are not built here: they
#      are release binaries, and `.ci/run`'s `cargo clippy --all-targets` checks that they
#      compile);
#   3. runs every test from those artefacts inside a new network namespace that holds only
#      loopback (multicast on, 224.0.0.0/4 routed to lo), so DDS cannot leave the machine,
#      with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and ROS_LOCALHOST_ONLY=1 as well. Two
#      lanes run at once: the binaries that speak DDS or Zenoh (node_*, node_zenoh among
#      them: its router takes port 7447, replay_live, examples, colcon_workspace; each test
#      binary has its own
#      ROS_DOMAIN_ID range, see unique_domain_id in tests/common) one binary after another,
#      and every other test binary beside them; then the doc tests. Each lane's output is
#      printed whole when both are done, with libtest's `test result:` line per binary.
#   usage: scripts/test-all.sh              everything, as above
#          scripts/test-all.sh ARGS...      `cargo test --offline ARGS...` in the namespace
#                                           (after steps 1 and 2), e.g. --test node_topics
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = --lanes ]; then
  # inside the namespace: $2 lists "name<TAB>executable" of every test binary
  lane() { # lane LOG NAME=EXE...: runs the binaries in order; status 1 if any failed
    local log=$1 rc=0 t0 e
    shift
    for e in "$@"; do
      t0=$(date +%s)
      echo "     Running ${e%%=*} (${e#*=})" >>"$log"
      "${e#*=}" >>"$log" 2>&1 || rc=1
      echo "     (${e%%=*}: $(($(date +%s) - t0)) s)" >>"$log"
    done
    return $rc
  }
  dds=()
  rest=()
  while IFS=$'\t' read -r name exe; do
    case $name in
      # node_zenoh (Zenoh router on 7447 and peers) is matched by node_*: one at a time
      node_* | node_zenoh | replay_live | examples | colcon_workspace) dds+=("$name=$exe") ;;
      *) rest+=("$name=$exe") ;;
    esac
  done <"$2"
  logs=target/test-all-logs
  rm -rf "$logs"
  mkdir -p "$logs"
  t0=$(date +%s)
  lane "$logs/dds.log" "${dds[@]}" &
  a=$!
  lane "$logs/rest.log" "${rest[@]}" &
  b=$!
  rc=0
  wait $a || rc=1
  wait $b || rc=1
  cat "$logs/rest.log" "$logs/dds.log"
  echo "     (both lanes: $(($(date +%s) - t0)) s)"
  cargo test --offline --doc || rc=1
  if [ $rc = 0 ]; then echo "test-all: every test binary passed"; else echo "test-all: FAILED (see above)"; fi
  exit $rc
fi

bash scripts/setup-peers.sh
list=target/test-all-executables.txt
cargo test --no-run --lib --bins --tests --examples --timings --message-format=json-render-diagnostics |
  python3 -c '
import json, sys
for line in sys.stdin:
    try:
        m = json.loads(line)
    except ValueError:
        continue
    if m.get("reason") == "compiler-artifact" and m.get("profile", {}).get("test") and m.get("executable"):
        kind = m["target"]["kind"]
        # examples are compiled, not run, as plain cargo test does: tests/examples.rs runs
        # them itself, with their arguments
        if "bench" not in kind and "example" not in kind:
            print(m["target"]["name"] + "\t" + m["executable"])
' >"$list"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_LOCALHOST_ONLY=1
net='ip link set lo up && ip link set lo multicast on && { ip route add 224.0.0.0/4 dev lo 2>/dev/null || true; }'
if [ "$(id -u)" = 0 ]; then ns=(unshare -n); else ns=(unshare -rn); fi
if [ $# -gt 0 ]; then
  exec "${ns[@]}" -- bash -c "$net && exec \"\$@\"" isolated cargo test --offline "$@"
fi
exec "${ns[@]}" -- bash -c "$net && exec \"\$@\"" isolated bash scripts/test-all.sh --lanes "$list"
