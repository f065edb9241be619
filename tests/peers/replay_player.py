"""A minimal `ros2 bag play --clock` for the live-replay test, in rclpy, plus a recorder.

    replay_player.py BAG [--rate R] [--clock-lead-ms MS] [--settle S] [--match-timeout S]
                         [--speed-topic T] [--aoa-topic T] [--output-topic T]

Reads BAG with rosbags, waits until a node subscribes to both input topics and publishes
on the output topic, then plays the inputs at their recorded times (scaled by --rate):
for each message at bag time t it publishes /clock = t (rosgraph_msgs/Clock), waits
--clock-lead-ms so the node's sim clock is at t when the sample arrives, then publishes the
recorded message. Everything the node publishes on the output topic is recorded and
printed, after --settle seconds of quiet at the end, in bag_read.py's format:

    P <topic> <clock when received> <stamp_sec> <stamp_nanosec> <frame_id> <numbers...>
      <status> <status_text>

Speaks DDS: run it only inside a loopback-only network namespace.
"""

import argparse
import os
import sys
import threading
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from builtin_interfaces.msg import Time
from flipper_lift_msgs.msg import LiftPrediction
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from peer_output import prediction_line


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("bag")
    ap.add_argument("--rate", type=float, default=1.0)
    ap.add_argument("--clock-lead-ms", type=float, default=3.0)
    ap.add_argument("--settle", type=float, default=1.5)
    ap.add_argument("--match-timeout", type=float, default=30.0)
    ap.add_argument("--speed-topic", default="/flow_speed")
    ap.add_argument("--aoa-topic", default="/angle_of_attack")
    ap.add_argument("--output-topic", default="/lift_prediction")
    a = ap.parse_args()

    ts = get_typestore(Stores.ROS2_JAZZY)
    msgs = []
    with Reader(a.bag) as r:
        conns = [c for c in r.connections if c.topic in (a.speed_topic, a.aoa_topic)]
        for c, t, raw in r.messages(connections=conns):
            msgs.append((t, c.topic, ts.deserialize_cdr(raw, c.msgtype).data))
    msgs.sort(key=lambda m: m[0])
    if not msgs:
        print("no input messages", file=sys.stderr)
        return 2

    rclpy.init()
    node = rclpy.create_node("replay_player")
    rel = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    clock_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    clock_pub = node.create_publisher(Clock, "/clock", clock_qos)
    pubs = {a.speed_topic: node.create_publisher(Float64, a.speed_topic, rel),
            a.aoa_topic: node.create_publisher(Float64, a.aoa_topic, rel)}
    got = []
    lock = threading.Lock()
    current = [0]

    def on_prediction(m):
        with lock:
            got.append((current[0], m))

    node.create_subscription(LiftPrediction, a.output_topic, on_prediction, rel)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    spinner = threading.Thread(target=ex.spin, daemon=True)
    spinner.start()

    def stamp(ns):
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    deadline = time.monotonic() + a.match_timeout
    while time.monotonic() < deadline:
        if (all(p.get_subscription_count() > 0 for p in pubs.values())
                and clock_pub.get_subscription_count() > 0
                and node.count_publishers(a.output_topic) > 0):
            break
        time.sleep(0.05)
    else:
        print("the node did not match the player's topics", file=sys.stderr)
        return 3
    time.sleep(1.0)  # let discovery settle both ways

    t0 = msgs[0][0]
    clock_pub.publish(Clock(clock=stamp(t0 - 1_000_000)))
    time.sleep(0.2)
    lead = a.clock_lead_ms / 1000.0
    start = time.monotonic() + lead
    for t, topic, value in msgs:
        due = start + (t - t0) * 1e-9 / a.rate
        now = time.monotonic()
        if due - lead > now:
            time.sleep(due - lead - now)
        else:
            start += now - (due - lead)  # a late answer shifts the rest of the schedule
        clock_pub.publish(Clock(clock=stamp(t)))
        # the node's reader has the clock before the sample is sent (reliable: acked)
        clock_pub.wait_for_all_acked(Duration(seconds=1))
        with lock:
            current[0] = t
        time.sleep(lead)
        with lock:
            before = len(got)
        pubs[topic].publish(Float64(data=float(value)))
        # lockstep (a test player, unlike `ros2 bag play`): DDS keeps order within a topic
        # but not across the two input topics, so wait for the node's answer to this
        # sample (on_input mode: one prediction per sample once both inputs are known)
        # before playing the next one
        wait_until = time.monotonic() + 2.0
        while time.monotonic() < wait_until:
            with lock:
                if len(got) > before:
                    break
            time.sleep(0.0005)
    last = -1
    while True:
        time.sleep(a.settle)
        with lock:
            n = len(got)
        if n == last:
            break
        last = n
    with lock:
        for t, m in got:
            print(prediction_line(a.output_topic, t, m))
    # leave at once: tearing rclpy down while the daemon spinner thread is inside the
    # executor aborts the process ("terminate called without an active exception")
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
