"""The benchmark's reference: read a rosbag2 bag with `rosbags` and deserialise every
message, doing nothing else. Prints {"messages": N, "seconds": S} (time of the read
alone, after imports).

    bag_read_only.py BAG
"""

import json
import sys
import time

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore


def main() -> int:
    ts = get_typestore(Stores.ROS2_JAZZY)
    t0 = time.perf_counter()
    n = 0
    with Reader(sys.argv[1]) as r:
        for c, _t, raw in r.messages():
            ts.deserialize_cdr(raw, c.msgtype)
            n += 1
    dt = time.perf_counter() - t0
    print(json.dumps({"messages": n, "seconds": dt}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
