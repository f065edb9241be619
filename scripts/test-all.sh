#!/usr/bin/env bash
# The whole test suite, from a fresh machine:
#   1. installs what the tests need (scripts/setup-peers.sh: rclpy, rosbags, flipper_lift_msgs);
#   2. builds every target while the network is there (cargo build --all-targets);
#   3. runs every test with `cargo test --offline` inside a new network namespace that holds
#      only loopback (multicast on, 224.0.0.0/4 routed to lo), so DDS cannot leave the machine,
#      with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and ROS_LOCALHOST_ONLY=1 as well.
#   usage: scripts/test-all.sh [extra cargo test args...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-peers.sh
cargo build --all-targets
inner='ip link set lo up && ip link set lo multicast on && { ip route add 224.0.0.0/4 dev lo 2>/dev/null || true; } && exec "$@"'
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_LOCALHOST_ONLY=1
if [ "$(id -u)" = 0 ]; then ns=(unshare -n); else ns=(unshare -rn); fi
exec "${ns[@]}" -- bash -c "$inner" isolated cargo test --offline "$@"
