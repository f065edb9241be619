"""Zenoh peers of the node in rmw_zenoh's wire format, with the `eclipse-zenoh` Python
binding (no ROS 2 middleware): the keys, attachments and liveliness tokens are written out
here from rmw_zenoh's design (ros2/rmw_zenoh docs/design.md, liveliness_utils.cpp), the CDR
is rosbags' with the flipper_lift_msgs types registered from msg/, and every type hash comes
from rosidl's generated type-description JSON (share/<pkg>/msg|srv/<Name>.json of the peers'
venv and msgs-install), not from project code.

  zenoh_peer.py router PORT
      a Zenoh router listening on tcp/127.0.0.1:PORT; prints {"kind": "ready"}, runs until killed
  zenoh_peer.py predict ENDPOINT MODE "U,A;U,A;..." [GAP]
      (MODE client: through the router at ENDPOINT; peer: listen on ENDPOINT, the node
      connects) waits for the node's tokens, then per pair publishes U on flow_speed and,
      GAP seconds later (default 0), A on angle_of_attack, each with the 33-byte attachment,
      and prints the prediction that follows A: {"kind": "prediction", "input": [U, A],
      "msg": {...}, "key": ..., "attachment": [len, seq]}
  zenoh_peer.py outputs ENDPOINT MODE TOPIC "U,A;..."
      per pair publishes U and A, prints the prediction on TOPIC for it and the wrench of the
      same stamp: {"kind": "wrench", "input", "msg", "frame_id", "stamp_ns", "force", "torque",
      "count_same_stamp", "key"}; then inputs at 20 Hz for 2.5 s and every diagnostics message
      received: {"kind": "diagnostics", "key", "status": [{"name", "level", "message",
      "hardware_id", "values": {...}}]}
  zenoh_peer.py kinematic ENDPOINT MODE "VX,VY,VZ,WX,WY,WZ|CX,CY,CZ|JOINT=POS"
      inputs.mode kinematic: velocity, current and joint_states stamped 1000 s, in bursts;
      prints the prediction stamped 1000 s: {"kind": "prediction", "msg": {...}}
  zenoh_peer.py curve ENDPOINT MODE
      a late joiner: an advanced subscriber with history on lift_curve; prints {"kind": "curve", ...}
  zenoh_peer.py params ENDPOINT MODE NODE
      get_parameters, then set_parameters (inputs.timeout 0.7: accepted; wing.semi_span -1:
      refused; wing.semi_span 2.0: accepted after a rebuild), get again; prints each answer
  zenoh_peer.py tokens ENDPOINT MODE
      prints every liveliness token of the domain: {"kind": "tokens", "keys": [...]}
  zenoh_peer.py bench ENDPOINT MODE N
      N round trips angle_of_attack -> lift_prediction; prints {"kind": "latency", "s": [...]}

The domain is ROS_DOMAIN_ID. Scouting is off: only ENDPOINT is used (loopback).
"""
import json
import os
import secrets
import struct
import sys
import threading
import time
from pathlib import Path

import numpy as np
import zenoh
from zenoh import ext as zext
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from peer_output import curve_dict, num, out, pred_dict

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = int(os.environ.get("ROS_DOMAIN_ID", "0"))
PEERS = Path(os.environ.get("FLIPPER_LIFT_PEERS", ROOT / ".peers"))


def rosidl_hash(pkg, kind, name):
    """RIHS01 of pkg/kind/name from rosidl's generated JSON (venv or msgs-install)."""
    for base in (PEERS / "venv/share", PEERS / "msgs-install/share"):
        f = base / pkg / kind / f"{name}.json"
        if f.exists():
            for h in json.loads(f.read_text())["type_hashes"]:
                if h["type_name"] == f"{pkg}/{kind}/{name}":
                    return h["hash_string"]
    raise SystemExit(f"no rosidl type description for {pkg}/{kind}/{name}")


def typestore():
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for n in ("LiftPrediction", "LiftCurve"):
        types.update(get_types_from_msg((ROOT / "msg/msg" / f"{n}.msg").read_text(), f"flipper_lift_msgs/msg/{n}"))
    srv = {
        "rcl_interfaces/msg/GetParameters_Request": "string[] names",
        "rcl_interfaces/msg/GetParameters_Response": "rcl_interfaces/ParameterValue[] values",
        "rcl_interfaces/msg/SetParameters_Request": "rcl_interfaces/Parameter[] parameters",
        "rcl_interfaces/msg/SetParameters_Response": "rcl_interfaces/SetParametersResult[] results",
    }
    for name, text in srv.items():
        types.update(get_types_from_msg(text, name))
    ts.register(types)
    return ts


def key(name, pkg, kind, ty):
    """rmw_zenoh's data key: <domain>/<name>/<pkg>::<kind>::dds_::<Type>_/<RIHS01>."""
    return f"{DOMAIN}/{name.strip('/')}/{pkg}::{kind}::dds_::{ty}_/{rosidl_hash(pkg, kind, ty)}"


class Attach:
    """rmw_zenoh's attachment: seq i64 LE, source timestamp i64 LE, gid as 16 bytes with a
    one-byte length (zenoh-ext serialization) = 33 bytes."""

    def __init__(self):
        self.gid = secrets.token_bytes(16)
        self.seq = 0

    def next(self):
        self.seq += 1
        return struct.pack("<qqB", self.seq, time.time_ns(), 16) + self.gid


def session(endpoint, mode):
    c = zenoh.Config()
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("timestamping/enabled", "true")
    if mode == "router":
        c.insert_json5("mode", '"router"')
        c.insert_json5("listen/endpoints", json.dumps([endpoint]))
    elif mode == "peer":
        c.insert_json5("mode", '"peer"')
        c.insert_json5("listen/endpoints", json.dumps([endpoint]))
    else:
        c.insert_json5("mode", '"client"')
        c.insert_json5("connect/endpoints", json.dumps([endpoint]))
    return zenoh.open(c)


def tokens(s, timeout=2.0):
    return sorted(str(r.ok.key_expr) for r in s.liveliness().get(f"@ros2_lv/{DOMAIN}/**", timeout=timeout) if r.ok)


def wait_tokens(s, needles, timeout=30.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        ks = tokens(s, 1.0)
        if all(any(n in k for k in ks) for n in needles):
            return ks
        time.sleep(0.2)
    raise SystemExit(f"timeout waiting for the node's tokens {needles}; saw {tokens(s)}")


def own_token(s, kind, topic, pkg, ty, qos):
    """A liveliness token for our own endpoint (so the node's graph counts it)."""
    zid = str(s.info.zid())
    t = (f"@ros2_lv/{DOMAIN}/{zid}/0/{secrets.randbelow(1000) + 10}/{kind}/%/%/zenoh_peer/"
         f"{topic.replace('/', '%')}/{pkg}::msg::dds_::{ty}_/{rosidl_hash(pkg, 'msg', ty)}/{qos}")
    return s.liveliness().declare_token(t)


class Predictions:
    """Every message on a topic (default lift_prediction), decoded, with its key, attachment
    length and sequence number, and the time it came."""

    def __init__(self, s, ts, topic="/lift_prediction", pkg="flipper_lift_msgs", ty="LiftPrediction"):
        self.ts = ts
        self.type = f"{pkg}/msg/{ty}"
        self.cv = threading.Condition()
        self.items = []
        self.sub = s.declare_subscriber(key(topic, pkg, "msg", ty), self.on)

    def on(self, sample):
        m = self.ts.deserialize_cdr(bytes(sample.payload.to_bytes()), self.type)
        a = bytes(sample.attachment.to_bytes()) if sample.attachment is not None else b""
        seq = struct.unpack("<q", a[:8])[0] if len(a) >= 8 else None
        with self.cv:
            self.items.append((m, str(sample.key_expr), [len(a), seq], time.perf_counter()))
            self.cv.notify_all()

    def count(self):
        with self.cv:
            return len(self.items)

    def wait_beyond(self, n, timeout):
        with self.cv:
            self.cv.wait_for(lambda: len(self.items) > n, timeout)
            return self.items[n] if len(self.items) > n else None


def float_publishers(s, ts):
    pubs = {}
    for name in ("flow_speed", "angle_of_attack"):
        p = s.declare_publisher(key(f"/{name}", "std_msgs", "msg", "Float64"))
        pubs[name] = (p, Attach(), own_token(s, "MP", f"/{name}", "std_msgs", "Float64", "::,10:,:,:,,"))
    Float64 = ts.types["std_msgs/msg/Float64"]

    def put(name, x):
        p, a, _ = pubs[name]
        p.put(bytes(ts.serialize_cdr(Float64(data=float(x)), "std_msgs/msg/Float64")), attachment=a.next())
    return put


def ready_for_inputs(s):
    return wait_tokens(s, ["/MS/", "%flow_speed/std_msgs::msg::dds_::Float64_/", "%lift_prediction/"])


def predict(endpoint, mode, pairs, gap=0.0):
    ts = typestore()
    s = session(endpoint, mode)
    preds = Predictions(s, ts)
    put = float_publishers(s, ts)
    ready_for_inputs(s)
    time.sleep(1.0)  # the node's subscriber is declared with its token; let routes settle
    for i, pair in enumerate(pairs.split(";")):
        u, a = (float(x) for x in pair.split(","))
        n = preds.count()
        put("flow_speed", u)
        if i > 0:  # the prediction after U (none before the first A)
            preds.wait_beyond(n, 5.0)
        if gap:
            time.sleep(gap)
        n = preds.count()
        put("angle_of_attack", a)
        # the prediction of this pair: its inputs, or INVALID_INPUT (zeros) for a bad one
        # (a late prediction of U with the previous A is skipped)
        deadline = time.time() + 10.0
        while True:
            got = preds.wait_beyond(n, max(deadline - time.time(), 0.0))
            if got is None:
                raise SystemExit(f"no prediction after ({u}, {a})")
            m = got[0]
            if m.status == 4 or (m.flow_speed == u and m.angle_of_attack == a):
                break
            n += 1
        m, k, att, _ = got
        out(kind="prediction", input=[num(u), num(a)], msg=pred_dict(m), key=k, attachment=att)


def outputs(endpoint, mode, topic, pairs):
    """Per pair, the prediction on `topic` (remapped or not) and the wrench with its stamp;
    then the first diagnostics message."""
    ts = typestore()
    s = session(endpoint, mode)
    preds = Predictions(s, ts, topic)
    wrenches = Predictions(s, ts, "/wrench", "geometry_msgs", "WrenchStamped")
    diags = Predictions(s, ts, "/diagnostics", "diagnostic_msgs", "DiagnosticArray")
    put = float_publishers(s, ts)
    wait_tokens(s, ["%flow_speed/std_msgs::msg::dds_::Float64_/", "%" + topic.strip("/").replace("/", "%") + "/",
                    "%wrench/"])
    time.sleep(1.0)
    stamp = lambda h: h.stamp.sec * 10**9 + h.stamp.nanosec  # noqa: E731
    for pair in pairs.split(";"):
        u, a = (float(x) for x in pair.split(","))
        put("flow_speed", u)
        put("angle_of_attack", a)
        deadline = time.time() + 10.0
        found = None
        while found is None and time.time() < deadline:
            with preds.cv:
                ms = [m for (m, *_r) in preds.items if m.flow_speed == u and m.angle_of_attack == a]
            with wrenches.cv:
                ws = list(wrenches.items)
            for m in ms:
                same = [w for w in ws if stamp(w[0].header) == stamp(m.header)]
                if same:
                    found = (m, same)
                    break
            time.sleep(0.02)
        if found is None:
            raise SystemExit(f"no prediction and wrench for ({u}, {a})")
        m, same = found
        w, wkey = same[0][0], same[0][1]
        f, t = w.wrench.force, w.wrench.torque
        out(kind="wrench", input=[num(u), num(a)], msg=pred_dict(m), frame_id=w.header.frame_id,
            stamp_ns=stamp(w.header), force=[f.x, f.y, f.z], torque=[t.x, t.y, t.z],
            count_same_stamp=len(same), key=wkey)
    # inputs at 20 Hz for 2.5 s (fresh inputs: the status can be OK), then every diagnostics
    # message received since the start
    for i in range(50):
        put("flow_speed", 2.0)
        put("angle_of_attack", 0.1)
        time.sleep(0.05)
    with diags.cv:
        got = list(diags.items)
    if not got:
        raise SystemExit("no diagnostics")
    for d, dkey, *_r in got:
        out(kind="diagnostics", key=dkey, status=[
            dict(name=st.name, level=int(st.level), message=st.message, hardware_id=st.hardware_id,
                 values={kv.key: kv.value for kv in st.values}) for st in d.status])


def kinematic(endpoint, mode, case):
    """inputs.mode kinematic: velocity (TwistStamped), current (Vector3Stamped) and
    joint_states (JointState) on rmw_zenoh keys, stamped 1000 s, in bursts until the
    prediction stamped 1000 s comes (at least two bursts, as tests/peers/kin_peer.py)."""
    ts = typestore()
    s = session(endpoint, mode)
    preds = Predictions(s, ts)
    vel, cur, joint = case.split("|")
    v = [float(x) for x in vel.split(",")]
    c = [float(x) for x in cur.split(",")]
    name, pos = joint.split("=")
    T = ts.types
    stamp = T["builtin_interfaces/msg/Time"](sec=1000, nanosec=0)
    hdr = T["std_msgs/msg/Header"](stamp=stamp, frame_id="")
    V3 = T["geometry_msgs/msg/Vector3"]
    msgs = [
        ("/velocity", "geometry_msgs", "TwistStamped", T["geometry_msgs/msg/TwistStamped"](
            header=hdr, twist=T["geometry_msgs/msg/Twist"](linear=V3(*v[0:3]), angular=V3(*v[3:6])))),
        ("/current", "geometry_msgs", "Vector3Stamped", T["geometry_msgs/msg/Vector3Stamped"](
            header=hdr, vector=V3(*c))),
        ("/joint_states", "sensor_msgs", "JointState", T["sensor_msgs/msg/JointState"](
            header=hdr, name=[name], position=np.array([float(pos)]), velocity=np.array([], dtype=np.float64),
            effort=np.array([], dtype=np.float64))),
    ]
    pubs = []
    for topic, pkg, ty, m in msgs:
        pub = s.declare_publisher(key(topic, pkg, "msg", ty))
        tok = own_token(s, "MP", topic, pkg, ty, "::,10:,:,:,,")
        pubs.append((pub, Attach(), tok, bytes(ts.serialize_cdr(m, f"{pkg}/msg/{ty}"))))
    wait_tokens(s, ["%velocity/geometry_msgs::msg::dds_::TwistStamped_/", "%current/",
                    "%joint_states/sensor_msgs::msg::dds_::JointState_/", "%lift_prediction/"])
    time.sleep(1.0)
    want = 1000 * 10**9
    t0 = time.time()
    bursts = 0
    while time.time() - t0 < 15.0:
        for pub, a, _t, data in pubs:
            pub.put(data, attachment=a.next())
        bursts += 1
        time.sleep(0.1)
        with preds.cv:
            mine = [m for (m, *_r) in preds.items
                    if m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == want]
        if bursts >= 2 and mine:
            out(kind="prediction", msg=pred_dict(mine[-1]))
            return
    raise SystemExit(f"no prediction stamped {want} for {case}")


def simtime(endpoint, mode):
    """/clock (rosgraph_msgs/Clock) from 500 s in 50 ms steps, each step followed by the two
    inputs, until predictions come and 2 s of sim time more; prints the sim-time range sent
    and the stamps of every prediction (the node runs with use_sim_time)."""
    ts = typestore()
    s = session(endpoint, mode)
    preds = Predictions(s, ts)
    put = float_publishers(s, ts)
    cp = s.declare_publisher(key("/clock", "rosgraph_msgs", "msg", "Clock"))
    _tok = own_token(s, "MP", "/clock", "rosgraph_msgs", "Clock", "::,10:,:,:,,")
    ca = Attach()
    T = ts.types
    wait_tokens(s, ["%clock/rosgraph_msgs::msg::dds_::Clock_/", "%flow_speed/", "%lift_prediction/"])
    time.sleep(1.0)
    first = t = 500 * 10**9
    t0 = time.time()
    end = None
    while time.time() - t0 < 30.0 and (end is None or t <= end):
        c = T["rosgraph_msgs/msg/Clock"](clock=T["builtin_interfaces/msg/Time"](sec=t // 10**9, nanosec=t % 10**9))
        cp.put(bytes(ts.serialize_cdr(c, "rosgraph_msgs/msg/Clock")), attachment=ca.next())
        put("flow_speed", 2.0)
        put("angle_of_attack", 0.1)
        time.sleep(0.025)
        if end is None and preds.count() > 0:
            end = t + 2 * 10**9
        t += 50_000_000
    time.sleep(0.3)
    with preds.cv:
        stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for (m, *_r) in preds.items]
    out(kind="simtime", first_clock=first, last_clock=t - 50_000_000, stamps=stamps)


def curve(endpoint, mode):
    ts = typestore()
    s = session(endpoint, mode)
    got = []
    ev = threading.Event()

    def on(sample):
        got.append(ts.deserialize_cdr(bytes(sample.payload.to_bytes()), "flipper_lift_msgs/msg/LiftCurve"))
        ev.set()
    # as rmw_zenoh subscribes a transient-local topic: history of late publishers
    sub = zext.declare_advanced_subscriber(
        s, key("/lift_curve", "flipper_lift_msgs", "msg", "LiftCurve"),
        history=zext.HistoryConfig(detect_late_publishers=True), handler=on)
    if not ev.wait(30.0):
        raise SystemExit("no lift_curve from the publication cache")
    out(kind="curve", msg=curve_dict(got[0]))
    del sub


def call(s, ts, node, srv, req_type, resp_type, req):
    k = f"{DOMAIN}/{node.strip('/')}/{srv}/rcl_interfaces::srv::dds_::{rosidl_srv_name(srv)}_/" + \
        rosidl_hash("rcl_interfaces", "srv", rosidl_srv_name(srv))
    a = Attach()
    replies = s.get(k, payload=bytes(ts.serialize_cdr(req, req_type)), attachment=a.next(), timeout=30.0)
    for r in replies:
        if r.ok is not None:
            return ts.deserialize_cdr(bytes(r.ok.payload.to_bytes()), resp_type)
        raise SystemExit(f"{srv}: error reply {r.err}")
    raise SystemExit(f"{srv}: no reply on {k}")


def rosidl_srv_name(srv):
    return {"get_parameters": "GetParameters", "set_parameters": "SetParameters"}[srv]


def value_dict(v):
    return dict(type=v.type, double=v.double_value, integer=v.integer_value, string=v.string_value)


def params(endpoint, mode, node):
    ts = typestore()
    s = session(endpoint, mode)
    wait_tokens(s, ["/SS/", "%get_parameters/rcl_interfaces::srv::dds_::GetParameters_/"])
    T = ts.types
    names = ["inputs.timeout", "wing.semi_span", "no.such"]

    def get():
        r = call(s, ts, node, "get_parameters", "rcl_interfaces/msg/GetParameters_Request",
                 "rcl_interfaces/msg/GetParameters_Response", T["rcl_interfaces/msg/GetParameters_Request"](names=names))
        out(kind="get", names=names, values=[value_dict(v) for v in r.values])

    get()
    PV, P = T["rcl_interfaces/msg/ParameterValue"], T["rcl_interfaces/msg/Parameter"]

    def dbl(x):
        # rosbags takes primitive arrays as numpy arrays
        return PV(type=3, bool_value=False, integer_value=0, double_value=x, string_value="",
                  byte_array_value=np.array([], dtype=np.uint8), bool_array_value=np.array([], dtype=bool),
                  integer_array_value=np.array([], dtype=np.int64),
                  double_array_value=np.array([], dtype=np.float64), string_array_value=[])
    req = T["rcl_interfaces/msg/SetParameters_Request"](parameters=[
        P(name="inputs.timeout", value=dbl(0.7)), P(name="wing.semi_span", value=dbl(-1.0)),
        P(name="wing.semi_span", value=dbl(2.0))])
    r = call(s, ts, node, "set_parameters", "rcl_interfaces/msg/SetParameters_Request",
             "rcl_interfaces/msg/SetParameters_Response", req)
    out(kind="set", results=[dict(successful=bool(x.successful), reason=x.reason) for x in r.results])
    get()


def bench(endpoint, mode, n):
    ts = typestore()
    s = session(endpoint, mode)
    preds = Predictions(s, ts)
    put = float_publishers(s, ts)
    ready_for_inputs(s)
    time.sleep(1.0)
    put("flow_speed", 2.6)
    preds.wait_beyond(0, 0.5)
    lat = []
    for i in range(n + 10):
        c = preds.count()
        t0 = time.perf_counter()
        put("angle_of_attack", 0.05 + 0.001 * (i % 50))
        got = preds.wait_beyond(c, 5.0)
        if got is None:
            raise SystemExit("bench: a prediction did not come")
        if i >= 10:  # warm-up left out
            lat.append(got[3] - t0)
    out(kind="latency", s=lat)


def main():
    cmd = sys.argv[1]
    if cmd == "router":
        s = session(f"tcp/127.0.0.1:{sys.argv[2]}", "router")
        out(kind="ready", zid=str(s.info.zid()))
        while True:
            time.sleep(3600)
    endpoint, mode = sys.argv[2], sys.argv[3]
    if cmd == "predict":
        predict(endpoint, mode, sys.argv[4], float(sys.argv[5]) if len(sys.argv) > 5 else 0.0)
    elif cmd == "outputs":
        outputs(endpoint, mode, sys.argv[4], sys.argv[5])
    elif cmd == "kinematic":
        kinematic(endpoint, mode, sys.argv[4])
    elif cmd == "simtime":
        simtime(endpoint, mode)
    elif cmd == "curve":
        curve(endpoint, mode)
    elif cmd == "params":
        params(endpoint, mode, sys.argv[4])
    elif cmd == "tokens":
        s = session(endpoint, mode)
        out(kind="tokens", keys=wait_tokens(s, ["%lift_curve/", "%get_parameters/", "%rosout/"]))
    elif cmd == "bench":
        bench(endpoint, mode, int(sys.argv[4]))
    else:
        raise SystemExit(f"unknown command {cmd}")


if __name__ == "__main__":
    main()
