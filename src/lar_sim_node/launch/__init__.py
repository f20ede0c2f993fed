"""The launcher: starts every node of the graph as its own process.

``plan`` (options, validation, node parameters), ``processes`` (spawn, watch, stop),
``handshake`` (the launcher's rclpy node: readiness, start, diagnostics), ``results``
(run folder → result and summary), ``launcher`` (the run itself).
"""

from lar_sim_node.launch.launcher import GraphRun, NodeDiedError, launch, run_graph
from lar_sim_node.launch.plan import LaunchOptions, Plan, node_command, prepare
from lar_sim_node.launch.processes import stop_process

__all__ = ["GraphRun", "LaunchOptions", "NodeDiedError", "Plan", "launch", "node_command",
           "prepare", "run_graph", "stop_process"]
