"""rosbag2 recordings in MCAP storage, without rosbag2 (which is not on PyPI).

:class:`BagRecorder` writes already-serialised (CDR) messages into a rosbag2 bag
directory - ``metadata.yaml`` plus ``.mcap`` files, chunk-compressed, optionally split
(:mod:`squeal_ros.io.mcap_bag`) - that ``ros2 bag info``/``ros2 bag play`` and Foxglove
open; a bag whose recorder was killed reads up to its last complete chunk.
:func:`read_run` loads a run for analysis from either such a bag (or a bare
``.mcap`` file inside it) or an ``.npz`` written by ``squeal simulate --out``.

Nothing here imports rclpy; the ``record`` node hands over raw CDR bytes.
"""
from __future__ import annotations

import os
from pathlib import Path
from collections.abc import Iterable

import numpy as np

from squeal_ros.io.mcap_bag import BagWriter, ScanReport, deserialize, scan_bag

#: message type of every topic a node of this package publishes, by topic name (relative
#: names, as the nodes advertise them; ``/clock`` and ``/diagnostics`` without the slash):
#: the topics ``record`` can record.  ``test/unit/test_record_topics.py`` reads every
#: ``create_publisher`` call in ``squeal_ros/nodes`` and fails on a topic missing here.
TOPIC_TYPES = {
    # wheel (nodes/wheel_outputs.py): blocks, the clock, diagnostics
    'contact_velocity': 'std_msgs/msg/Float64MultiArray',
    'friction_force': 'std_msgs/msg/Float64MultiArray',
    'sound_pressure': 'std_msgs/msg/Float64MultiArray',
    'observer_velocity': 'std_msgs/msg/Float64MultiArray',
    'feedback_force': 'std_msgs/msg/Float64MultiArray',
    'clock': 'rosgraph_msgs/msg/Clock',
    'diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
    # spectrum (nodes/spectrum.py)
    'spectrum': 'std_msgs/msg/Float64MultiArray',
    'friction_spectrum': 'std_msgs/msg/Float64MultiArray',
    'third_octave_bands': 'std_msgs/msg/Float64MultiArray',
    'squeal_frequency': 'std_msgs/msg/Float64',
    'squeal_level': 'std_msgs/msg/Float64',
    'squealing': 'std_msgs/msg/Bool',
    'squeal_mode': 'std_msgs/msg/Int32MultiArray',
    'sound_level_a': 'std_msgs/msg/Float64',
    # controller (nodes/controller.py) and route (nodes/route.py)
    'controller_status': 'std_msgs/msg/String',
    'control_force_block': 'std_msgs/msg/Float64MultiArray',
    'control_force': 'std_msgs/msg/Float64',
    'crabbing_speed': 'std_msgs/msg/Float64',
    'rolling_speed': 'std_msgs/msg/Float64',
    'route_state': 'std_msgs/msg/Float64MultiArray',
}

#: what ``record`` records without ``topics``: the wheel's contact velocity and friction
#: force (what ``squeal analyze`` judges), its inputs, the spectrum node's verdict and
#: dB(A), the clock and diagnostics.  Not ``sound_pressure``: a third block stream (as
#: large as ``contact_velocity``) that ``squeal analyze`` does not read.
DEFAULT_TOPICS = ['contact_velocity', 'friction_force', 'crabbing_speed', 'control_force',
                  'control_force_block', 'squeal_frequency', 'squeal_level', 'squealing',
                  'sound_level_a', '/clock', '/diagnostics']


class BagRecorder(BagWriter):
    """Write CDR-serialised messages to a rosbag2 (MCAP) bag directory.

    See :class:`squeal_ros.io.mcap_bag.BagWriter` for the options (chunk compression,
    chunk size, splitting by size or duration, offered QoS profiles).
    """


def _bag_dir(path: Path) -> Path:
    return path.parent if path.suffix == '.mcap' else path


def read_bag_blocks(path: str | os.PathLike, topic_suffix: str, progress=None
                    ) -> tuple[np.ndarray, np.ndarray, str]:
    """Concatenated (t, x) of all blocks on the first topic ending in ``topic_suffix``.

    Blocks follow the contract of :mod:`squeal_ros.nodes.blocks` (time channel, value
    channel); duplicates and overlaps (a replayed block) are dropped, gaps kept.
    ``progress`` is called with the fraction of the topic's blocks decoded.
    Returns (t, x, topic name).
    """
    bag = _bag_dir(Path(path))
    report = ScanReport()
    found: dict[str, list] = {}
    for topic, msgtype, _, raw in scan_bag(bag, lambda name: name.rstrip('/').endswith(
            topic_suffix), report):
        found.setdefault(topic, []).append((msgtype, raw))
    names = [name for name in report.counts if name.rstrip('/').endswith(topic_suffix)]
    if not names:
        raise ValueError(f'{bag}: no topic ending in {topic_suffix!r}; topics: '
                         f'{sorted(report.counts)}')
    topic = names[0]
    ts, xs = [], []
    last = -np.inf
    blocks = found.get(topic, [])
    for i, (msgtype, raw) in enumerate(blocks):
        if progress is not None and i % 64 == 0:
            progress(i / len(blocks))
        t, x = _block_arrays(deserialize(raw, msgtype))
        keep = t > last
        if np.any(keep):
            ts.append(t[keep])
            xs.append(x[keep])
            last = t[keep][-1]
    if not ts:
        raise ValueError(f'{bag}: topic {topic} holds no samples')
    return np.concatenate(ts), np.concatenate(xs), topic


def _block_arrays(msg) -> tuple[np.ndarray, np.ndarray]:
    data = np.asarray(msg.data, dtype=float)
    dims = msg.layout.dim
    if len(dims) != 2 or dims[0].size != 2:
        raise ValueError('recorded message does not follow the 2-D block contract')
    n = int(dims[1].size)
    off = int(msg.layout.data_offset)
    row = int(dims[1].stride) or n       # element (i, j) at data_offset + dim[1].stride i + j
    return data[off:off + n], data[off + row:off + row + n]


def read_run(path: str | os.PathLike, topic: str | None = None, progress=None):
    """(t, velocity, friction_force or None, modes or None) of a run file or recording.

    ``progress`` (a recording) is called with the fraction read (velocity, then force).

    ``path`` is a ``.npz`` from ``squeal simulate --out`` or a rosbag2 MCAP bag
    (directory, or the ``.mcap`` inside it) recorded from the wheel's topics.
    ``modes`` is an object with ``frequency_hz`` and ``labels`` when known.
    """
    p = Path(path)
    if not p.exists():
        raise ValueError(f'{p}: no such file or directory')
    if p.suffix.lower() == '.npz':
        with np.load(p) as data:
            missing = [k for k in ('t', 'velocity') if k not in data]
            if missing:
                raise ValueError(f'{p}: lacks {", ".join(missing)}; allowed: an npz written by '
                                 'squeal simulate --out')
            modes = None
            if 'mode_frequency_hz' in data:
                modes = _Modes(data['mode_frequency_hz'], data['mode_m'], data['mode_n'])
            F = data['friction_force'] if 'friction_force' in data else None
            return data['t'], data['velocity'], F, modes
    try:
        t, v, found = read_bag_blocks(p, topic or 'contact_velocity', None if progress is None
                                      else (lambda f: progress(0.5 * f)))
    except ValueError:
        raise
    except Exception as err:     # rosbags' reader errors: not a bag
        raise ValueError(f'{p}: not a run (.npz) or a rosbag2 recording: {err}') from None
    sibling = (found[:-len('contact_velocity')] if found.endswith('contact_velocity')
               else '') + 'friction_force'
    try:
        tf, F, _ = read_bag_blocks(p, sibling, None if progress is None
                                   else (lambda f: progress(0.5 + 0.5 * f)))
    except ValueError:
        return t, v, None, None
    if not np.array_equal(tf, t):
        F = np.interp(t, tf, F)
    return t, v, F, None


def longest_contiguous(t: np.ndarray) -> tuple[slice, int]:
    """Slice of the longest stretch of ``t`` without gaps, and the number of gaps.

    A gap is a step larger than 1.5 times the median sample interval (a dropped
    block, or a restart of the wheel).
    """
    if len(t) < 3:
        return slice(0, len(t)), 0
    step = np.diff(t)
    dt = float(np.median(step))
    breaks = np.flatnonzero((step > 1.5 * dt) | (step <= 0)) + 1
    edges = np.concatenate([[0], breaks, [len(t)]])
    k = int(np.argmax(np.diff(edges)))
    return slice(int(edges[k]), int(edges[k + 1])), int(len(breaks))


class _Modes:
    """Minimal modal table (frequency_hz, labels) for analysis of stored runs."""

    def __init__(self, frequency_hz: Iterable[float], m: Iterable[int], n: Iterable[int]):
        self.frequency_hz = np.asarray(frequency_hz, dtype=float)
        self.m = np.asarray(m, dtype=int)
        self.n = np.asarray(n, dtype=int)

    @property
    def labels(self) -> list[tuple[int, int]]:
        return list(zip(self.m.tolist(), self.n.tolist(), strict=True))


def bag_summary(path: str | os.PathLike) -> dict:
    """Topic -> message count of a bag (what ``ros2 bag info`` lists), counted by scanning
    the files, so a bag whose recorder was killed counts what it saved."""
    report = ScanReport()
    for _ in scan_bag(_bag_dir(Path(path)), lambda name: False, report):
        pass
    return dict(report.counts)
