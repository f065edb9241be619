"""The running node's parameter services through rclpy (tests/params_services.rs).

usage: python params_services_peer.py arrays NODE_FQN
           double-array parameters: describe, set atomically, get, a refusal, and the
           /parameter_events carrying the array
       python params_services_peer.py budget NODE_FQN
           geometries over numerics.build_budget: each set is refused with its reason and the
           node's values stay; then a cheap geometry change is accepted (the node still builds)
Prints JSON lines (see peer_output.out).
"""
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_parameter_events
from rcl_interfaces.msg import ParameterEvent
from peer_output import out


def wait_future(node, fut, timeout=30.0):
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    if not fut.done():
        raise SystemExit("timeout waiting for a service response")
    return fut.result()


def arrays(node, cl, fqn):
    events = []
    node.create_subscription(ParameterEvent, '/parameter_events',
                             lambda e: events.append(e) if e.node == fqn else None,
                             qos_profile_parameter_events)
    names = list(wait_future(node, cl.list_parameters(['wing'], 0)).result.names)
    out(kind='list', names=names)
    ds = wait_future(node, cl.describe_parameters(['wing.chord_table.span_fraction'])).descriptors
    out(kind='describe', type=ds[0].type, fr=[[r.from_value, r.to_value] for r in ds[0].floating_point_range],
        description=ds[0].description)
    before = wait_future(node, cl.get_parameters(['wing.chord_table.span_fraction'])).values[0]
    out(kind='before', type=before.type, values=list(before.double_array_value))
    time.sleep(0.5)
    r = wait_future(node, cl.set_parameters_atomically([
        Parameter('wing.planform', Parameter.Type.STRING, 'table'),
        Parameter('wing.chord_table.span_fraction', Parameter.Type.DOUBLE_ARRAY, [0.0, 0.3, 1.0]),
        Parameter('wing.chord_table.chord_fraction', Parameter.Type.DOUBLE_ARRAY, [1.0, 0.9, 0.3]),
    ])).result
    out(kind='set', ok=r.successful, reason=r.reason)
    got = wait_future(node, cl.get_parameters(['wing.chord_table.span_fraction',
                                               'wing.chord_table.chord_fraction'])).values
    out(kind='get', types=[v.type for v in got], values=[list(v.double_array_value) for v in got])
    bad = wait_future(node, cl.set_parameters([
        Parameter('wing.chord_table.span_fraction', Parameter.Type.DOUBLE_ARRAY, [0.0, 2.0])])).results[0]
    out(kind='refusal', ok=bad.successful, reason=bad.reason)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2.0:
        rclpy.spin_once(node, timeout_sec=0.05)
    changed = [[p.name, p.value.type, list(p.value.double_array_value), p.value.string_value]
               for e in events for p in e.changed_parameters]
    out(kind='events', changed=changed)


def budget(node, cl, fqn):
    for name, value in [('numerics.modes', 4096), ('numerics.stations', 20000), ('bumps.wavenumber', 400)]:
        t0 = time.monotonic()
        r = wait_future(node, cl.set_parameters([Parameter(name, Parameter.Type.INTEGER, value)])).results[0]
        out(kind='set', name=name, ok=r.successful, reason=r.reason, seconds=time.monotonic() - t0)
    got = wait_future(node, cl.get_parameters(['numerics.modes', 'numerics.stations', 'bumps.wavenumber'])).values
    out(kind='after', values=[v.integer_value for v in got])
    r = wait_future(node, cl.set_parameters([Parameter('bumps.wavenumber', Parameter.Type.INTEGER, 20)])).results[0]
    out(kind='cheap', ok=r.successful, reason=r.reason)


def main():
    cmd, fqn = sys.argv[1], sys.argv[2]
    rclpy.init()
    node = Node(f'params_{cmd}_peer')
    cl = AsyncParameterClient(node, fqn)
    if not cl.wait_for_services(timeout_sec=20.0):
        raise SystemExit("parameter services not found")
    {'arrays': arrays, 'budget': budget}[cmd](node, cl, fqn)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
