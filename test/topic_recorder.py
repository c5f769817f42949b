"""A node that keeps every message of some topics, for the node tests to read."""
import threading

from rclpy.node import Node

from squeal_ros.nodes.qos import BLOCK_QOS


class Recorder:
    """Subscribe ``topics`` ({name: message type}) on a node of its own in ``ctx``."""

    def __init__(self, ctx, topics):
        self.node = Node('recorder', context=ctx)
        self.lock = threading.Lock()
        self.data = {t: [] for t in topics}
        for topic, kind in topics.items():
            self.node.create_subscription(kind, topic, self._cb(topic), BLOCK_QOS)

    def _cb(self, topic):
        def cb(msg):
            with self.lock:
                self.data[topic].append(msg)
        return cb

    def get(self, topic):
        """The messages of ``topic`` so far."""
        with self.lock:
            return list(self.data[topic])
