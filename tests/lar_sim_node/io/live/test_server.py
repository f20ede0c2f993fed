"""The live view's WebSocket server, spoken to by a real Foxglove-protocol client.

Every graph topic is advertised as CDR with a ``ros2msg`` schema that decodes the bytes;
``/tf``, ``/lar/scene`` and the location fixes decode with their advertised protobuf
schemas; a ``setParameters`` from the client changes a real PID controller's K_P.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from foxglove_ws import FoxgloveClient, decode_cdr, decode_protobuf

from lar_controller.manager import ControllerManager
from lar_sim_node.io import scene as sc
from lar_sim_node.io.bag.storage import default_typestore, serialize
from lar_sim_node.io.live import ros2msg as rm
from lar_sim_node.io.live.bridge import BridgeCore
from lar_sim_node.io.live.params import ManagerParameters
from lar_sim_node.io.live.server import LIVE_TOPICS, SCENE_TOPICS, LiveServer
from lar_sim_node.sim.loop import controller_context

W = np.array([[400.0, 0.0, 0.0], [-200.0, 346.4, 0.0], [-200.0, -346.4, 0.0]])


@pytest.fixture
def manager(scenario) -> ControllerManager:
    s = scenario("calm")
    return ControllerManager(controller_context(s), "pid", lambda _c: {})


@pytest.fixture
def server(manager):
    srv = LiveServer(LIVE_TOPICS, W, target=ManagerParameters(manager), port=0)
    yield srv
    srv.close()


def _batch(t: float) -> bytes:
    """A one-sample truth batch (PoseArray: platform, aerostat) stamped ``t`` [s]."""
    ts = default_typestore()
    T = ts.types
    ns = rm.time_ns(t)

    def pose(p, q):
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]),
            orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]))

    q = sc.euler_to_quaternion(np.array([0.0, 0.0, 0.5]))
    msg = T["geometry_msgs/msg/PoseArray"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
            sec=ns // 10**9, nanosec=ns % 10**9), frame_id="lar_world"),
        poses=[pose((0.1, 0.0, 175.0), (0.0, 0.0, 0.0, 1.0)), pose((0.0, 0.0, 335.0), q)])
    return serialize(msg, "geometry_msgs/msg/PoseArray")


def _feed(srv: LiveServer, stop: threading.Event) -> None:
    """The bridge's path: serialized graph messages in (the truth as its batch), scene
    from the truth poses."""
    core = BridgeCore(srv, W)
    k = 0
    while not stop.is_set():
        t = k * 0.01
        core.on_message("/clock", rm.clock_cdr(t))
        core.on_message("/lar/truth/batch", _batch(t))
        core.on_message("/lar/winch/state", rm.joint_state_cdr(
            t, ["winch_1", "winch_2", "winch_3"] * 2, position=np.arange(6.0),
            velocity=np.zeros(6)))
        k += 1
        time.sleep(0.005)


def test_channels_decode_with_their_advertised_schemas(server: LiveServer) -> None:
    stop = threading.Event()
    th = threading.Thread(target=_feed, args=(server, stop), daemon=True)
    th.start()
    c = FoxgloveClient(f"ws://127.0.0.1:{server.port}")
    try:
        c.pump(2.0)
    finally:
        stop.set()
        th.join()
        c.close()
    info = c.got.server_info
    assert "parameters" in info["capabilities"] and "time" in info["capabilities"]
    assert set(LIVE_TOPICS) | set(SCENE_TOPICS) <= set(c.got.channels)
    for topic, msgtype in LIVE_TOPICS.items():
        assert c.got.channels[topic]["schemaName"] == msgtype
    ch = c.got.channels
    t_ns, data = c.got.messages["/lar/truth/platform"][-1]
    pose = decode_cdr(ch["/lar/truth/platform"], data)
    assert (pose.pose.position.x, pose.pose.position.z) == (0.1, 175.0)
    assert pose.header.frame_id == "lar_world"
    assert pose.header.stamp.sec * 10**9 + pose.header.stamp.nanosec == t_ns  # sim time
    js = decode_cdr(ch["/lar/winch/state"], c.got.messages["/lar/winch/state"][-1][1])
    assert list(js.position) == [0, 1, 2, 3, 4, 5] and js.name[3] == "winch_1"
    assert c.got.times and c.got.times[-1] >= c.got.messages["/clock"][0][0]

    tf = decode_protobuf(ch["/tf"], c.got.messages["/tf"][-1][1])
    frames = {(f.parent_frame_id, f.child_frame_id): f for f in tf.transforms}
    assert set(frames) == {("map", "lar_world"), ("lar_world", "lar_platform"),
                           ("lar_world", "lar_aerostat")}
    assert frames[("lar_world", "lar_aerostat")].translation.z == 335.0
    assert frames[("lar_world", "lar_aerostat")].rotation.z == pytest.approx(np.sin(0.25))
    scene = decode_protobuf(ch["/lar/scene"], c.got.messages["/lar/scene"][-1][1])
    ents = {e.id: e for e in scene.entities}
    assert {"tether_1", "tether_2", "tether_3", "leash", "winch_1", "platform",
            "aerostat"} <= set(ents)
    ends = [(p.x, p.y, p.z) for p in ents["tether_2"].lines[0].points]
    assert ends == [tuple(W[1]), (0.1, 0.0, 175.0)]  # winch → platform
    fix = decode_protobuf(ch["/lar/location/platform"],
                          c.got.messages["/lar/location/platform"][-1][1])
    lat, lon, _h = sc.enu_to_geodetic(sc.world_to_enu(np.array([0.1, 0.0, 175.0])))
    assert (fix.latitude, fix.longitude) == pytest.approx((lat, lon), abs=1e-12)
    assert fix.latitude == pytest.approx(49.3208, abs=1e-4)
    # scene, /tf and fixes at 10 Hz of sim time: ~10 truth messages per scene update
    n_truth, n_scene = c.count("/lar/truth/aerostat"), c.count("/lar/scene")
    assert n_scene >= 2 and n_truth / n_scene == pytest.approx(10, rel=0.25)


def test_parameter_round_trip_changes_the_controller(server, manager) -> None:
    c = FoxgloveClient(f"ws://127.0.0.1:{server.port}")
    try:
        got = {p["name"]: p["value"] for p in c.request("getParameters", "all",
                                                       parameterNames=[])}
        assert got["/lar_controller.kp"] == pytest.approx(0.3)  # Table 5.2 default
        assert got["/lar_controller.controller"] == "pid"
        assert len(got["/lar_controller.setpoint"]) == 3
        back = c.request("setParameters", "set", parameters=[
            {"name": "/lar_controller.kp", "value": 1.25}])
        assert back == [{"name": "/lar_controller.kp", "type": "float64", "value": 1.25}]
        assert manager.controller.params["kp"] == 1.25
        whole = c.request("setParameters", "int", parameters=[
            {"name": "/lar_controller.kp", "value": 2}])  # typed as an integer in JSON
        assert whole[0]["value"] == 2.0 and manager.controller.params["kp"] == 2.0
        back = c.request("setParameters", "again", parameters=[
            {"name": "/lar_controller.kp", "value": 1.25}])
        bad = c.request("setParameters", "bad", parameters=[
            {"name": "/lar_controller.kp", "value": -1.0}])  # refused by the schema
        assert bad[0]["value"] == 1.25 and manager.controller.params["kp"] == 1.25
    finally:
        c.close()
