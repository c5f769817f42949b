"""The record node in a process of its own: a SIGKILL loses only the incomplete chunk;
the offered QoS is stored and Ctrl-C ends it quietly."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor

from squeal_ros.io.recording import bag_summary, read_bag_blocks

from block_series import tone_blocks
from helpers import ROOT


# --------------------------------------------------------------------------- record node
def _record_process(args, env):
    code = 'import sys; from squeal_ros.nodes.record import main; sys.exit(main(sys.argv))'
    return subprocess.Popen([sys.executable, '-c', code, '--ros-args', *args], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def _node_env(domain: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONPATH=ROOT,
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def _publish_until(ros_context, pub_node, pub, raws, done, timeout=30.0):
    """Publish blocks at 100 Hz from the test's own node until ``done()``."""
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(pub_node)
    deadline = time.monotonic() + timeout
    k = 0
    try:
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        while not done() and time.monotonic() < deadline and k < len(raws):
            pub.publish(raws[k])
            k += 1
            ex.spin_once(timeout_sec=0.01)
    finally:
        ex.shutdown()
    return k


def test_record_node_survives_sigkill_up_to_the_last_complete_chunk(ros_context, tmp_path):
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64MultiArray

    from squeal_ros.nodes.wheel import BLOCK_QOS
    t, v, raws = tone_blocks(400)
    msgs = [deserialize_message(r, Float64MultiArray) for r in raws]
    out = tmp_path / 'killed'
    proc = _record_process(['-p', f'output:={out}', '-p', 'topics:=[contact_velocity]',
                            '-p', 'chunk_size:=200000'],
                           _node_env(ros_context.get_domain_id()))
    node = rclpy.create_node('killed_source', context=ros_context)
    pub = node.create_publisher(Float64MultiArray, 'contact_velocity', BLOCK_QOS)

    def saved() -> int:
        return sum(f.stat().st_size for f in out.glob('*.mcap')) if out.exists() else 0
    try:
        sent = _publish_until(ros_context, node, pub, msgs, lambda: saved() > 1_000_000)
    finally:
        proc.kill()                                   # SIGKILL: no close, no footer
        proc.wait(timeout=10)
        node.destroy_node()
    assert saved() > 1_000_000, proc.stderr.read()
    assert (out / 'metadata.yaml').exists()
    t2, v2, topic = read_bag_blocks(out, 'contact_velocity')
    assert topic == '/contact_velocity'
    # everything of the complete chunks, contiguous from the first block on
    assert t2.size >= 1_000_000 // 27_000 * 1667 // 2 and t2.size <= sent * 1667
    assert np.array_equal(t2, t[:t2.size]) and np.array_equal(v2, v[:v2.size])
    assert bag_summary(out)['/contact_velocity'] == t2.size // 1667


def test_record_node_stores_offered_qos_and_stops_quietly(ros_context, tmp_path):
    import yaml
    from std_msgs.msg import Float64MultiArray

    from squeal_ros.nodes.wheel import BLOCK_QOS
    t, v, raws = tone_blocks(30)
    from rclpy.serialization import deserialize_message
    msgs = [deserialize_message(r, Float64MultiArray) for r in raws]
    out = tmp_path / 'qos'
    proc = _record_process(['-p', f'output:={out}', '-p', 'topics:=[contact_velocity]',
                            '-p', 'compression:=lz4'], _node_env(ros_context.get_domain_id()))
    node = rclpy.create_node('qos_source', context=ros_context)
    pub = node.create_publisher(Float64MultiArray, 'contact_velocity', BLOCK_QOS)
    try:
        _publish_until(ros_context, node, pub, msgs, lambda: False)
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
        node.destroy_node()
    assert proc.returncode == 0, err
    assert 'Failed to publish log message' not in err and 'Traceback' not in err, err
    assert f'wrote 30 messages to {out}' in err
    info = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    (topic,) = info['topics_with_message_count']
    (qos,) = topic['topic_metadata']['offered_qos_profiles']
    # what discovery tells of the wheel's BLOCK_QOS (history and depth are not announced
    # by DDS: rosbag2 records them as unknown/0 as well)
    assert (qos['reliability'], qos['durability'], qos['liveliness']) == \
        ('reliable', 'volatile', 'automatic')
    assert qos['history'] == 'unknown' and qos['depth'] == 0
    from mcap.reader import make_reader
    (f,) = out.glob('*.mcap')
    with open(f, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    (channel,) = summary.channels.values()
    assert yaml.safe_load(channel.metadata['offered_qos_profiles']) == [qos]
    assert {c.compression for c in summary.chunk_indexes} == {'lz4'}
