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
                          on_data: Callable[..., None], *,
                          drain_max: int = DRAIN_MAX, with_source_time: bool = False,
                          ) -> Subscription:
    """A raw subscription of ``node`` calling ``on_data(bytes)`` per message, or
    ``on_data(bytes, source_ns)`` with ``with_source_time`` (the publisher's DDS source
    timestamp [ns], the wall clock of the sending process)."""
    sub: Any = None

    def drain() -> None:
        for _ in range(drain_max):
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, True)
            if taken is None:
                return
            if with_source_time:
                on_data(taken[0], int(taken[1]["source_timestamp"]))
            else:
                on_data(taken[0])

    def callback(data: bytes) -> None:
        on_data(data)
        drain()

    def callback_info(data: bytes, info: Any) -> None:
        on_data(data, int(info["source_timestamp"]))
        drain()

    sub = node.create_subscription(msg_class, topic, callback_info if with_source_time
                                   else callback, qos, raw=True)
    return sub
