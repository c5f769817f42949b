"""A node that spends most of its time in rclpy callbacks and message conversion.

Run by test_ctrl_c.py in its own process: Ctrl-C at a random moment must end it
with status 0 and no traceback.
"""
import sys

from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from squeal_ros.nodes.entry import spin_node


class BusyNode(Node):
    def __init__(self):
        super().__init__('busy')
        self.pub = self.create_publisher(Float64MultiArray, 'busy', 10)
        self.create_subscription(Float64MultiArray, 'busy', self.on_block, 10)
        self.msg = Float64MultiArray(data=[0.5] * 2000)
        self.create_timer(0.0002, lambda: self.pub.publish(self.msg))
        self.received = 0

    def on_block(self, msg):
        self.received += 1
        if self.received == 20:
            print('busy', flush=True)


if __name__ == '__main__':
    sys.exit(spin_node(BusyNode, 'busy', None))
