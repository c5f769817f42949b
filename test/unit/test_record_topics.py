"""Every topic a node of the package publishes is recordable: ``record``'s known types
(squeal_ros/io/recording.py TOPIC_TYPES) hold each ``create_publisher`` call of
squeal_ros/nodes with its message type, read from the source (nothing imported), and the
record page and ``squeal analyze`` name each of them."""
import ast
import pathlib
import re

import pytest

from helpers import ROOT
from squeal_ros.cli.analyze import _TOPIC_KINDS
from squeal_ros.io.recording import DEFAULT_TOPICS, TOPIC_TYPES

NODES = pathlib.Path(ROOT) / 'squeal_ros' / 'nodes'
RECORD_PAGE = pathlib.Path(ROOT) / 'docs' / 'nodes' / 'record.md'


def published_topics(source: str, where: str) -> dict[str, str]:
    """Topic name (leading '/' stripped) -> 'pkg/msg/Type' of every ``create_publisher``
    call in ``source``; a call whose type or topic is not a literal name is an error (the
    test could not check it)."""
    tree = ast.parse(source)
    types = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.endswith('.msg'):
            for alias in node.names:
                types[alias.asname or alias.name] = \
                    f'{node.module.split(".")[0]}/msg/{alias.name}'
    out = {}
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == 'create_publisher'):
            continue
        msg, topic = (node.args + [None, None])[:2]
        if not (isinstance(msg, ast.Name) and msg.id in types
                and isinstance(topic, ast.Constant) and isinstance(topic.value, str)):
            raise AssertionError(f'{where}:{node.lineno}: create_publisher without an '
                                 'imported message type and a literal topic name')
        out[topic.value.lstrip('/')] = types[msg.id]
    return out


def node_publications() -> dict[str, dict[str, str]]:
    """Module file name -> its published topics, for every module of squeal_ros/nodes."""
    return {p.name: published_topics(p.read_text(), str(p)) for p in sorted(NODES.glob('*.py'))}


def test_the_scan_reads_topics_and_types_and_refuses_what_it_cannot_read():
    src = ('from std_msgs.msg import Float64\nfrom rosgraph_msgs.msg import Clock\n'
           "a = n.create_publisher(Float64, 'level', 10)\n"
           "b = n.create_publisher(Clock, '/clock', 1) if on else None\n")
    assert published_topics(src, 'x.py') == {'level': 'std_msgs/msg/Float64',
                                             'clock': 'rosgraph_msgs/msg/Clock'}
    with pytest.raises(AssertionError, match=r'x.py:2: create_publisher without'):
        published_topics('from std_msgs.msg import Float64\n'
                         'pub = lambda name: n.create_publisher(Float64, name, 10)\n', 'x.py')


def test_every_topic_a_node_publishes_has_its_type_in_record():
    found = node_publications()
    # the wheel's, spectrum's, controller's and route's publishers are all seen
    assert {'contact_velocity', 'friction_force', 'sound_pressure', 'observer_velocity',
            'feedback_force', 'clock', 'diagnostics'} <= set(found['wheel_outputs.py'])
    assert {'sound_level_a', 'squeal_mode', 'spectrum'} <= set(found['spectrum.py'])
    assert {'controller_status', 'control_force_block'} <= set(found['controller.py'])
    assert {'rolling_speed', 'route_state'} <= set(found['route.py'])
    for module, topics in found.items():
        for topic, msgtype in topics.items():
            assert TOPIC_TYPES.get(topic) == msgtype, \
                f'{module} publishes {topic} ({msgtype}); record knows {TOPIC_TYPES.get(topic)}'
    published = {t for topics in found.values() for t in topics}
    assert set(TOPIC_TYPES) == published, 'record knows topics no node publishes: ' \
        f'{sorted(set(TOPIC_TYPES) - published)}'
    assert {t.lstrip('/') for t in DEFAULT_TOPICS} <= set(TOPIC_TYPES)


def test_analyze_says_what_each_recordable_topic_is():
    assert set(_TOPIC_KINDS) == set(TOPIC_TYPES)


def test_the_record_page_lists_every_recordable_topic_and_the_defaults():
    text = RECORD_PAGE.read_text()
    rows = {}
    for line in text.splitlines():
        m = re.match(r'\| `/?(\w+)` \| (\w+/msg/\w+) \| (yes|no) \|', line)
        if m:
            rows[m.group(1)] = (m.group(2), m.group(3) == 'yes')
    assert rows == {t: (msgtype, t in {d.lstrip('/') for d in DEFAULT_TOPICS})
                    for t, msgtype in TOPIC_TYPES.items()}
