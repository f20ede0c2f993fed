"""A proportional controller of your own for the LAR graph (docs/controller_contract.md).

    lar run calm --controller external --run-dir /tmp/run   # says which ROS_DOMAIN_ID
    python examples/my_controller.py --ros-args --params-file /tmp/run/params.yaml

Per winch i: u̇_i = K_P (e_i − e_i(first tick)), e_i = |r_d − r_Wi| − |r − r_Wi| (eq. 3.23,
u̇ > 0 pays out), clipped to ±max_speed and max_accel·dt per tick. Holding the first
error makes the start bumpless, as the built-in PID's (K_I = K_D = 0: same trajectory).

The node is named ``lar_controller`` (its block of params.yaml, and the name the other
nodes count as the controller); ``announce_ready`` announces ``controller@<graph_id>``
with the run's ``graph_id`` parameter from params.yaml.
"""

import sys

import numpy as np
import rclpy
from geometry_msgs.msg import PointStamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from lar_msgs.ros.lockstep import LockstepTicks, announce_ready

K_P = 0.3  # proportional gain [1/s] (Table 5.2); ROS parameter "kp"
QOS = QoSProfile(depth=1000)  # reliable, volatile: the contract's "lockstep" profile


class MyController(Node):
    def __init__(self) -> None:
        super().__init__("lar_controller")  # the params.yaml block is lar_controller
        p = lambda name, default: self.declare_parameter(name, default).value  # noqa: E731
        self.W = np.reshape(p("winch_positions", [0.0] * 9), (-1, 3))  # r_Wi [m]
        p("setpoint", [0.0, 0.0, 175.0])  # r_d [m]; like "kp", read at every tick
        self.v_max, self.a_max = p("max_speed", 0.23), p("max_accel", 5.0)
        self.dt = 1.0 / p("rate_hz", 10.0)
        self.realtime = p("clock", "lockstep") == "realtime"
        p("kp", K_P)
        self.ticks = LockstepTicks(1.0 / self.dt, fix_lag_s=p("gps_lag_s", 0.0),
                                   n_winches=len(self.W))  # malformed input is dropped
        self.u, self.offset = np.zeros(len(self.W)), None
        self.pub = self.create_publisher(Float64MultiArray, "/lar/winch/commands", QOS)
        subs = [self.create_subscription(PointStamped, "/lar/gps/platform",
                                         lambda m: self.on("/lar/gps/platform", m), QOS),
                self.create_subscription(JointState, "/lar/load_cells",
                                         lambda m: self.on("/lar/load_cells", m), QOS)]
        announce_ready(self, [self.pub], subs)

    def on(self, topic, msg) -> None:
        if self.realtime:  # realtime: answer each fix, from the newest one
            fix = [msg.point.x, msg.point.y, msg.point.z] if topic.startswith("/lar/gps") else None
            due = [] if fix is None else [(None, {"/lar/gps/platform": np.array(fix)})]
        else:  # lockstep: exactly one command per tick, in tick order
            self.ticks.put(topic, msg)
            due = self.ticks.due()
        for t, got in due:
            u = np.zeros(len(self.W)) if got is None else self.law(got["/lar/gps/platform"])
            # lockstep: stamped with its tick (the drives pair by tick, drop stale ones)
            self.pub.publish(Float64MultiArray(data=[float(x) for x in u]) if t is None
                             else self.ticks.command(t, u))

    def law(self, r) -> np.ndarray:
        if not np.all(np.isfinite(r)):
            return self.u  # no fix: hold the last command
        kp, r_d = self.get_parameter("kp").value, np.array(self.get_parameter("setpoint").value)
        e = np.linalg.norm(r_d - self.W, axis=1) - np.linalg.norm(r - self.W, axis=1)
        if self.offset is None:
            self.offset = np.clip(-kp * e, -self.v_max, self.v_max)
        step = self.a_max * self.dt
        u = np.clip(kp * e + self.offset, self.u - step, self.u + step)
        self.u = np.clip(u, -self.v_max, self.v_max)
        return self.u


if __name__ == "__main__":
    rclpy.init(args=sys.argv)
    try:
        rclpy.spin(MyController())
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
