"""Keeps the running node rebuilding (benches/node_latency.rs --rebuild): sets
numerics.stations alternately to two accepted but costly values, each set waiting for the
build it starts, until SIGTERM; prints one JSON line per answered set (ok, seconds).

usage: python rebuild_peer.py NODE_FQN STATIONS_A STATIONS_B
"""
import signal
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from peer_output import out

stop = False


def on_term(*_):
    global stop
    stop = True


def main():
    fqn, a, b = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    signal.signal(signal.SIGTERM, on_term)
    rclpy.init()
    node = Node('rebuild_peer')
    cl = AsyncParameterClient(node, fqn)
    if not cl.wait_for_services(timeout_sec=20.0):
        raise SystemExit("parameter services not found")
    out(kind='ready')
    i = 0
    while not stop:
        value = a if i % 2 == 0 else b
        t0 = time.monotonic()
        fut = cl.set_parameters([Parameter('numerics.stations', Parameter.Type.INTEGER, value)])
        while not stop and not fut.done():
            rclpy.spin_once(node, timeout_sec=0.05)
        if fut.done():
            r = fut.result().results[0]
            out(kind='set', stations=value, ok=r.successful, reason=r.reason, seconds=time.monotonic() - t0)
        i += 1
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
