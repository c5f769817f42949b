"""Node ``record``: write topics of the package's nodes to a rosbag2 MCAP recording.

``squeal record --ros-args -p output:=run_bag`` subscribes to the topics in
``topics`` (default :data:`~squeal_ros.io.recording.DEFAULT_TOPICS`; any topic of
:data:`~squeal_ros.io.recording.TOPIC_TYPES`, the message type of every topic a node
of this package publishes; relative names, so ``-r __ns:=/bogie1/wheel_l`` records one
wheel) and writes every message, still serialised, with its receipt time into a bag
directory (``metadata.yaml`` + ``.mcap``) that ``ros2 bag info``, ``ros2 bag play`` and
Foxglove open, and that ``squeal analyze`` reads.

Subscriptions are raw (no deserialisation), RELIABLE with a deep queue, so
recording costs little and keeps bursts.  Storage: MCAP chunks of ``chunk_size``
bytes compressed with ``compression`` (zstd by default, lz4 or none), a new file
every ``split_size`` MB and/or ``split_duration`` s when set; each topic's channel
carries the QoS profiles its publishers offer (read from the graph at the topic's
first message) and so does ``metadata.yaml``.  A recorder killed with SIGKILL
leaves a bag readable up to its last complete chunk (see
:mod:`squeal_ros.io.mcap_bag`).
"""
from __future__ import annotations

import datetime
import sys

from rclpy.node import Node
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from rclpy.exceptions import InvalidParameterValueException, ParameterException
from rclpy.parameter import Parameter

from squeal_ros.io.paths import check_new_directory
from squeal_ros.params import ParameterError
from squeal_ros.io.mcap_bag import COMPRESSIONS, qos_dict
from squeal_ros.io.recording import DEFAULT_TOPICS, TOPIC_TYPES, BagRecorder
from .entry import spin_node
from .qos import RECORD_QOS
from .rclpy_compat import parameter_overrides
from .ros_params import refuse_unknown_overrides



def offered_qos(node: Node, topic: str) -> list[dict]:
    """The QoS profiles the publishers of ``topic`` offer, in rosbag2's metadata format."""
    profiles = []
    for info in node.get_publishers_info_by_topic(topic):
        q = info.qos_profile
        profiles.append(qos_dict(
            history=q.history.name.lower(), depth=q.depth,
            reliability=q.reliability.name.lower(), durability=q.durability.name.lower(),
            deadline_ns=q.deadline.nanoseconds, lifespan_ns=q.lifespan.nanoseconds,
            liveliness=q.liveliness.name.lower(),
            liveliness_lease_duration_ns=q.liveliness_lease_duration.nanoseconds))
    return profiles


def _msg_class(type_name: str):
    pkg, _, name = type_name.split('/')
    module = __import__(f'{pkg}.msg', fromlist=[name])
    return getattr(module, name)


class RecordNode(Node):
    """Raw subscriber that appends every message to a :class:`BagRecorder`."""

    def __init__(self, **kwargs):
        super().__init__('record', **kwargs)
        stamp = datetime.datetime.now().strftime('%Y%m%d_%H%M%S')
        try:
            output = self._declare('output', f'squeal_{stamp}', 'Bag directory to create '
                                   '(rosbag2, MCAP storage).', 'a new directory')
            topics = self._declare('topics', DEFAULT_TOPICS, 'Topics to record (relative '
                                   'names resolve in the node namespace).',
                                   'a non-empty list of topic names')
            compression = self._declare('compression', 'zstd', 'MCAP chunk compression.',
                                        ', '.join(COMPRESSIONS))
            chunk_size = self._declare(
                'chunk_size', 1 << 20, 'Bytes of messages per MCAP chunk (before '
                'compression); a recorder killed with SIGKILL loses at most the chunk being '
                'filled.', '1024 ... 1073741824 bytes',
                integer_range=[IntegerRange(from_value=1024, to_value=1 << 30, step=1)])
            split_size = self._declare(
                'split_size', 0.0, 'Start a new .mcap file after this many MB (0: never) '
                '[MB].', '0 ... 1e6 MB',
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1e6)])
            split_duration = self._declare(
                'split_duration', 0.0, 'Start a new .mcap file after this many seconds '
                '(0: never) [s].', '0 ... 1e7 s',
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1e7)])
            refuse_unknown_overrides(self)
            if not topics:
                raise ParameterError('topics', f'{topics!r} records nothing; allowed: a '
                                     'non-empty list of: ' + ', '.join(sorted(TOPIC_TYPES)))
            if compression not in COMPRESSIONS:
                raise ParameterError('compression', f'{compression!r} is not offered; '
                                     'allowed: ' + ', '.join(COMPRESSIONS))
            check_new_directory(output, 'output')
        except ParameterError:
            super().destroy_node()
            raise
        self._output = output
        resolved = {}
        for topic in topics:
            key = topic.strip('/').split('/')[-1]
            if key not in TOPIC_TYPES:
                super().destroy_node()
                raise ParameterError('topics', f'{topic!r} has no known type; allowed: '
                                     + ', '.join(sorted(TOPIC_TYPES)))
            resolved[self.resolve_topic_name(topic)] = TOPIC_TYPES[key]
        try:
            self.recorder = BagRecorder(
                output, resolved, compression=compression, chunk_size=chunk_size,
                split_size=int(split_size * 1e6), split_duration=split_duration,
                qos_of=lambda topic: offered_qos(self, topic))
        except FileExistsError as err:
            super().destroy_node()
            raise ParameterError('output', f'{err}; allowed: a path that does not exist yet') \
                from None
        except OSError as err:
            super().destroy_node()
            raise ParameterError('output', f'cannot create {output}: {err.strerror or err}') \
                from None
        qos = RECORD_QOS
        self._subs = [self.create_subscription(_msg_class(msgtype), name,
                                               self._writer_for(name), qos, raw=True)
                      for name, msgtype in resolved.items()]
        self.get_logger().info(f'recording {len(resolved)} topics to {output} (MCAP, '
                               f'{compression} chunks of {chunk_size} bytes)')

    def _declare(self, name: str, default, description: str, allowed: str, **ranges):
        """Declare a read-only parameter; an override of the wrong type, out of range or
        with no value (``-p topics:=[]`` reaches rclpy untyped) is a ParameterError.  An
        integer for a number parameter is taken as that number."""
        desc = ParameterDescriptor(description=f'{description} Allowed: {allowed}.',
                                   read_only=True, **ranges)
        overrides = parameter_overrides(self)
        given = overrides.get(name)
        if isinstance(default, float) and given is not None \
                and given.type_ == Parameter.Type.INTEGER:
            overrides[name] = Parameter(name, value=float(given.value))
        try:
            value = self.declare_parameter(name, default, desc).value
        except InvalidParameterValueException:
            raise ParameterError(name, f'{given.value!r} is out of range; allowed: '
                                 f'{allowed}') from None
        except ParameterException:
            given = given.value if given is not None else None
            kind = {list: 'a list of text', str: 'text', int: 'an integer',
                    float: 'a number'}[type(default)]
            raise ParameterError(name, f'{given!r} is not {kind}; allowed: {allowed}') from None
        if value is None:
            raise ParameterError(name, f'no value (an empty list has no type in ROS); '
                                 f'allowed: {allowed}')
        return value

    def _writer_for(self, topic: str):
        def write(raw: bytes) -> None:
            self.recorder.write(topic, self.get_clock().now().nanoseconds, raw)
        return write

    def close(self) -> None:
        """Finish the bag."""
        self.recorder.close()

    def destroy_node(self):
        self.close()
        line = f'wrote {sum(self.recorder.counts.values())} messages to {self._output}'
        if self.context.ok():
            self.get_logger().info(line)
        else:   # the context was shut down first (externally): no /rosout any more
            print(f'[INFO] [{self.get_name()}]: {line}', file=sys.stderr, flush=True)
        return super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``record`` / ``squeal record``; args: full argv."""
    return spin_node(RecordNode, 'record', args, extra_params=[
        ('output', 'squeal_<date>_<time>', 'a new directory (bag: metadata.yaml + .mcap)'),
        ('topics', ', '.join(DEFAULT_TOPICS), 'a non-empty list of: '
         + ', '.join(sorted(TOPIC_TYPES))),
        ('compression', 'zstd', 'MCAP chunk compression: ' + ', '.join(COMPRESSIONS)),
        ('chunk_size', str(1 << 20), 'bytes per MCAP chunk (a SIGKILL loses at most one)'),
        ('split_size', '0', 'MB per .mcap file (0: one file)'),
        ('split_duration', '0', 'seconds per .mcap file (0: one file)')])
