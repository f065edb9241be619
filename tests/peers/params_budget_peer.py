"""Geometries over numerics.build_budget set through rclpy (tests/params_services.rs): each
set is refused with its reason and the node's values stay; then a cheap geometry change is
accepted (the node still builds).

usage: python params_budget_peer.py NODE_FQN      (prints JSON lines, see peer_output.out)
"""
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from peer_output import out


def wait_future(node, fut, timeout=30.0):
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    if not fut.done():
        raise SystemExit("timeout waiting for a service response")
    return fut.result()


def main():
    fqn = sys.argv[1]
    rclpy.init()
    node = Node('params_budget_peer')
    cl = AsyncParameterClient(node, fqn)
    if not cl.wait_for_services(timeout_sec=20.0):
        raise SystemExit("parameter services not found")
    for name, value in [('numerics.modes', 4096), ('numerics.stations', 20000), ('bumps.wavenumber', 400)]:
        t0 = time.monotonic()
        r = wait_future(node, cl.set_parameters([Parameter(name, Parameter.Type.INTEGER, value)])).results[0]
        out(kind='set', name=name, ok=r.successful, reason=r.reason, seconds=time.monotonic() - t0)
    got = wait_future(node, cl.get_parameters(['numerics.modes', 'numerics.stations', 'bumps.wavenumber'])).values
    out(kind='after', values=[v.integer_value for v in got])
    r = wait_future(node, cl.set_parameters([Parameter('bumps.wavenumber', Parameter.Type.INTEGER, 20)])).results[0]
    out(kind='cheap', ok=r.successful, reason=r.reason)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
