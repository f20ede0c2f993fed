"""Raw (serialized CDR) subscriptions that drain their queue in one callback.

The executor rebuilds its wait set for every callback, which costs far more than taking
a message; a recorder at 20 kHz keeps up only if each callback also takes what else is
queued on its subscription (up to ``drain_max`` messages, so that other topics and
timers get their turn).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

__all__ = ["DRAIN_MAX", "draining_subscription"]

DRAIN_MAX = 200
"""Messages taken per callback beyond the one delivered."""


def draining_subscription(node: Node, msg_class: Any, topic: str, qos: QoSProfile,
                          on_data: Callable[[bytes], None], *,
                          drain_max: int = DRAIN_MAX) -> Subscription:
    """A raw subscription of ``node`` calling ``on_data(bytes)`` per message."""
    sub: Any = None

    def callback(data: bytes) -> None:
        on_data(data)
        for _ in range(drain_max):
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, True)
            if taken is None:
                return
            on_data(taken[0])

    sub = node.create_subscription(msg_class, topic, callback, qos, raw=True)
    return sub
