"""The wire contract: topic names, standard message types, QoS, frame ids, units,
numpy⇄message converters, the lockstep inbox and the clock modes. Imports none of our
other packages; only the ``lar_msgs.ros`` subpackage (node base class, rclpy QoS
objects) imports rclpy."""

from lar_msgs.inbox import ClockMode, Inbox
from lar_msgs.qos import PROFILES, QosSpec
from lar_msgs.topics import TOPIC_BY_NAME, TOPICS, WORLD_FRAME, Topic, topic

__all__ = ["PROFILES", "TOPICS", "TOPIC_BY_NAME", "WORLD_FRAME", "ClockMode", "Inbox", "QosSpec",
           "Topic", "topic"]
