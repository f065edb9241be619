"""rclpy (Jazzy, Fast DDS) peers of the start-up bench (benches/startup.rs).

Every time printed is time.monotonic_ns() (CLOCK_MONOTONIC, the clock of Rust's Instant and
of the bench's clock_gettime), as JSON lines on stdout. Modes:
  controller SECONDS   a controller already running when the node starts: publishes
                       flow_speed 2.0 and angle_of_attack 0.1 every 2 ms on
                       RELIABLE writers; prints kind=started once its endpoints exist, then
                       kind=first at the first lift_prediction received, then kind=pred at
                       every change of the lift coefficient at the inputs (2.0, 0.1) (the
                       inputs never change, so a change is a new model: a geometry change)
  echo                 the baseline in place of flipper_lift: angle_of_attack in (sensor data
                       QoS, as the node's default inputs), a LiftPrediction carrying it out
                       (RELIABLE keep-last 10, as the node's output); prints kind=ready once
                       its endpoints exist
  setparam NAME VALUE  sets one double parameter of /flipper_lift; prints kind=set_sent
                       just before the request goes out and kind=set_result at the answer
  setparams N NAME V   N calls setting NAME to V, V+1, ... from one process, each from a
                       parameter client of its own; kind=set_call per call (sent, t, ok)
"""
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Float64
from flipper_lift_msgs.msg import LiftPrediction
from peer_output import out

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)


def now():
    return time.monotonic_ns()


def controller(seconds):
    node = Node('startup_controller')
    sp = node.create_publisher(Float64, '/flow_speed', RELIABLE)
    ap = node.create_publisher(Float64, '/angle_of_attack', RELIABLE)
    state = dict(first=False, cl=None)

    def on_prediction(m):
        t = now()
        if not state['first']:
            state['first'] = True
            out(kind='first', t=t, status=m.status)
        # same inputs every cycle, so a change of C_L is a change of the model
        if m.angle_of_attack == 0.1 and m.lift_coefficient != state['cl']:
            state['cl'] = m.lift_coefficient
            out(kind='pred', t=t, lift_coefficient=m.lift_coefficient)
    node.create_subscription(LiftPrediction, '/lift_prediction', on_prediction, RELIABLE)
    out(kind='started', t=now())
    t_end = time.monotonic() + float(seconds)
    while time.monotonic() < t_end:
        sp.publish(Float64(data=2.0))
        ap.publish(Float64(data=0.1))
        rclpy.spin_once(node, timeout_sec=0.002)


def echo():
    node = Node('startup_echo')
    pub = node.create_publisher(LiftPrediction, '/lift_prediction', RELIABLE)

    def on_aoa(m):
        pub.publish(LiftPrediction(flow_speed=2.0, angle_of_attack=m.data, status_text='ok'))
    node.create_subscription(Float64, '/angle_of_attack', on_aoa, qos_profile_sensor_data)
    out(kind='ready', t=now())
    rclpy.spin(node)


def setparam(name, value):
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    node = Node('startup_setparam')
    cl = AsyncParameterClient(node, '/flipper_lift')
    if not cl.wait_for_services(timeout_sec=20.0):
        raise SystemExit("parameter services not found")
    out(kind='set_sent', t=now())
    fut = cl.set_parameters([Parameter(name, Parameter.Type.DOUBLE, float(value))])
    rclpy.spin_until_future_complete(node, fut, timeout_sec=60.0)
    if not fut.done():
        raise SystemExit("no answer to set_parameters")
    r = fut.result().results[0]
    out(kind='set_result', t=now(), ok=r.successful, reason=r.reason)


def setparams(count, name, value):
    """`count` set_parameters calls from one process, each from a parameter client of its
    own (new request writers, so that each first request races the node's discovery of
    its writer): one line per call with the time from sending to the answer."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    node = Node('startup_setparams')
    for k in range(int(count)):
        cl = AsyncParameterClient(node, '/flipper_lift')
        if not cl.wait_for_services(timeout_sec=60.0):
            raise SystemExit("parameter services not found")
        t0 = now()
        fut = cl.set_parameters([Parameter(name, Parameter.Type.DOUBLE, float(value) + k)])
        rclpy.spin_until_future_complete(node, fut, timeout_sec=60.0)
        if not fut.done():
            raise SystemExit("no answer to set_parameters")
        r = fut.result().results[0]
        out(kind='set_call', call=k, sent=t0, t=now(), ok=r.successful, reason=r.reason)


def main():
    rclpy.init()
    mode = sys.argv[1]
    try:
        if mode == 'controller':
            controller(sys.argv[2])
        elif mode == 'echo':
            echo()
        elif mode == 'setparam':
            setparam(sys.argv[2], sys.argv[3])
        elif mode == 'setparams':
            setparams(sys.argv[2], sys.argv[3], sys.argv[4])
        else:
            raise SystemExit(f"unknown mode {mode}")
    except KeyboardInterrupt:
        pass


if __name__ == '__main__':
    main()
