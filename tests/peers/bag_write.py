"""Writes a rosbag2 bag of a flipper manoeuvre with the third-party `rosbags` package.

    bag_write.py OUT --storage mcap|sqlite3 [--samples N] [--rate HZ] [--start NS]
                 [--speed-topic T] [--aoa-topic T] [--aoa-type TYPE] [--gap-at I --gap S]
                 [--seed N] [--version 8|9] [--only speed|aoa] [--speed-hold N]

Both topics carry std_msgs/msg/Float64 (unless --aoa-type names another std_msgs type,
for the wrong-type test). Samples alternate: at each step k (time start + k/rate) the flow
speed is published, then the angle of attack half a period later. Speed and angle both
change every sample (0.5..4 m/s, -20..25 deg), deterministically from --seed. With
--gap-at I --gap S, the angle topic falls silent for S seconds after its I-th sample (a
stale stretch). With --speed-hold N the speed changes only every N-th step (a cruise with
rudder work: the angle still changes every step). Prints one JSON line: {"path": OUT, "messages": count}.
"""

import argparse
import json
import math
import random
import sys

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    ap.add_argument("--samples", type=int, default=200, help="samples per topic")
    ap.add_argument("--rate", type=float, default=100.0, help="Hz per topic")
    ap.add_argument("--start", type=int, default=1_700_000_000_000_000_000)
    ap.add_argument("--speed-topic", default="/flow_speed")
    ap.add_argument("--aoa-topic", default="/angle_of_attack")
    ap.add_argument("--aoa-type", default="std_msgs/msg/Float64")
    ap.add_argument("--gap-at", type=int, default=-1)
    ap.add_argument("--gap", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--version", type=int, default=9, choices=[8, 9])
    ap.add_argument("--only", choices=["speed", "aoa"], help="write only this topic")
    ap.add_argument("--speed-hold", type=int, default=1, help="speed changes every N steps")
    a = ap.parse_args()

    ts = get_typestore(Stores.ROS2_JAZZY)
    f64 = ts.types["std_msgs/msg/Float64"]
    rng = random.Random(a.seed)
    period = int(round(1e9 / a.rate))
    plugin = StoragePlugin.MCAP if a.storage == "mcap" else StoragePlugin.SQLITE3
    count = 0
    with Writer(a.out, version=a.version, storage_plugin=plugin) as w:
        if a.only != "aoa":
            cu = w.add_connection(a.speed_topic, "std_msgs/msg/Float64", typestore=ts)
        if a.only != "speed":
            ca = w.add_connection(a.aoa_topic, a.aoa_type, typestore=ts)
        aoa_cls = ts.types[a.aoa_type]
        gap_steps = int(round(a.gap * a.rate))
        for k in range(a.samples):
            t = a.start + k * period
            x = k / max(a.samples - 1, 1)
            du = 0.01 * (rng.random() - 0.5)
            if k % a.speed_hold == 0:
                u = 2.25 + 1.75 * math.sin(2 * math.pi * 3 * x) + du
                u = min(max(u, 0.5), 4.0)
            deg = 2.5 + 22.5 * math.sin(2 * math.pi * 5 * x + 0.3) + 0.05 * (rng.random() - 0.5)
            deg = min(max(deg, -20.0), 25.0)
            if a.only != "aoa":
                w.write(cu, t, ts.serialize_cdr(f64(data=u), "std_msgs/msg/Float64"))
                count += 1
            if a.only == "speed":
                continue
            if a.gap_at >= 0 and a.gap_at < k <= a.gap_at + gap_steps:
                continue  # the angle topic is silent here
            if a.aoa_type == "std_msgs/msg/Float64":
                msg = aoa_cls(data=math.radians(deg))
            elif a.aoa_type == "std_msgs/msg/String":
                msg = aoa_cls(data=str(deg))
            else:
                msg = aoa_cls(data=int(deg))
            w.write(ca, t + period // 2, ts.serialize_cdr(msg, a.aoa_type))
            count += 1
    print(json.dumps({"path": a.out, "messages": count}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
