"""A process that publishes bursts of std_msgs/Float64 on command (the wheel's held-input
test): argv = topics; each stdin line ``TOPIC START STEP N`` publishes START + i*STEP for
i = 1..N as fast as it can on a RELIABLE KEEP_LAST 100 publisher and answers ``done``.
It answers ``ready M`` once every topic has M subscriptions (M from ``SUBS``)."""
import os
import sys
import time

import rclpy
from rclpy.node import Node
from std_msgs.msg import Float64

sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..")))
from squeal_ros.nodes.qos import BLOCK_QOS  # noqa: E402


def main():
    rclpy.init(domain_id=int(os.environ['ROS_DOMAIN_ID']))
    node = Node('held_burst_publisher')
    pubs = {t: node.create_publisher(Float64, t, BLOCK_QOS) for t in sys.argv[1:]}
    want = int(os.environ.get('SUBS', '1'))
    end = time.monotonic() + 20
    while time.monotonic() < end and any(p.get_subscription_count() < want
                                         for p in pubs.values()):
        time.sleep(0.02)
    print('ready', min(p.get_subscription_count() for p in pubs.values()), flush=True)
    for line in sys.stdin:
        topic, start, step, n = line.split()
        pub, start, step = pubs[topic], float(start), float(step)
        for i in range(1, int(n) + 1):
            pub.publish(Float64(data=start + i * step))
        print('done', flush=True)
    time.sleep(1.0)        # the last messages' repairs, if any
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
