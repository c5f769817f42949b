"""The ``spectrum`` node in-process: squeal verdicts on the fig8b stream, bands, gaps, Δt
changes, block sizes, bad blocks, bad parameters, modal set from a params file or a node.

Every test has its own rclpy Context on its own domain (``ros_context``).  The
spectrum node spins on its own executor thread (as ``rclpy.spin`` does in
``main``), the test's feeder/probe node on another.  Blocks come from the physics
core (fig8b) or synthetic tones and are published faster than real time with
flow control (never more than 20 blocks ahead of what the node took), so the
node's time base - the sample times - is what every timing assertion uses.
Physics is checked against the same analysis run offline on the same samples."""
import math
import os
import threading
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Bool, Float64, Float64MultiArray, Int32MultiArray, MultiArrayDimension

from squeal_ros import analysis as A
from squeal_ros.model.iteration import Simulator
from squeal_ros.model.system import build_model
from squeal_ros.nodes.blocks import make_block
from squeal_ros.nodes.spectrum import BLOCK_QOS, INVALID_KINDS, SpectrumNode
from squeal_ros.params import ParameterError
from squeal_ros.params.paramfile import resolve

from conftest import ROOT
import helpers
from helpers import Spinner

CONFIG = os.path.join(ROOT, 'config')


DT = 6e-6


B = 1667                           # samples per default block (10 ms)


F_SQUEAL = 6460.0                  # fig8b limit cycle (6.46 kHz)


WINDOW, HOP, OFF_HOLD = 0.1, 0.1, 0.1   # the node's defaults


def params(**values):
    """rclpy Parameters; '__' in a name stands for '.'."""
    return [Parameter(k.replace('__', '.'), value=v) for k, v in values.items()]


def tone(n, dt, f0, rms, t0=0.0, noise=0.0, seed=0):
    t = t0 + np.arange(n) * dt
    x = math.sqrt(2) * rms * np.sin(2 * np.pi * f0 * t)
    if noise:
        x = x + noise * np.random.default_rng(seed).standard_normal(n)
    return t, x


def split(t, x, size=B):
    return [(t[i:i + size], x[i:i + size]) for i in range(0, len(t), size)]


OUTPUTS = {'spectrum': Float64MultiArray, 'friction_spectrum': Float64MultiArray,
           'third_octave_bands': Float64MultiArray, 'squeal_frequency': Float64,
           'squeal_level': Float64, 'squealing': Bool, 'squeal_mode': Int32MultiArray}


class Rig:
    """A spectrum node, and the test's node feeding blocks and recording the outputs."""

    def __init__(self, ctx, *, extra_nodes=(), wait_outputs=True, **values):
        values.setdefault('max_analysis_rate', 0.0)     # deterministic: analyse every window
        self.node = SpectrumNode(context=ctx, parameter_overrides=params(**values))
        self.probe = Node('probe', context=ctx)
        self.lock = threading.Lock()
        self.got = {name: [] for name in OUTPUTS}
        qos = BLOCK_QOS
        for name, kind in OUTPUTS.items():
            self.probe.create_subscription(kind, name, self._recorder(name), 1000)
        self.pub = {name: self.probe.create_publisher(Float64MultiArray, name, qos)
                    for name in ('contact_velocity', 'friction_force')}
        self.sent = {'contact_velocity': 0, 'friction_force': 0}
        self.ex_node = SingleThreadedExecutor(context=ctx)
        self.ex_node.add_node(self.node)
        self.ex_probe = SingleThreadedExecutor(context=ctx)
        self.ex_probe.add_node(self.probe)
        for n in extra_nodes:
            self.ex_probe.add_node(n)
        self.spinners = [Spinner(self.ex_node), Spinner(self.ex_probe)]
        node = self.node
        self.wait(lambda: all(p.get_subscription_count() >= 1 for p in self.pub.values())
                  and (not wait_outputs or all(
                      getattr(node, a).get_subscription_count() >= 1
                      for a in ('_pub_spec', '_pub_fspec', '_pub_bands', '_pub_freq',
                                '_pub_level', '_pub_squeal', '_pub_mode'))),
                  15, 'discovery')

    def _recorder(self, name):
        def record(msg):
            with self.lock:
                self.got[name].append(msg)
        return record

    @staticmethod
    def wait(predicate, timeout, what='condition'):
        helpers.wait(predicate, timeout, what, period=0.005)

    def publish(self, topic, msg, ahead=20):
        """Publish one message, never more than ``ahead`` messages before the node."""
        self.pub[topic].publish(msg)
        self.sent[topic] += 1
        self.wait(lambda: self.node.counts()[f'{topic}.taken'] >= self.sent[topic] - ahead,
                  30, f'{topic} intake')

    def feed(self, blocks, friction=None):
        """Publish (t, x) blocks on contact_velocity (and friction_force), in order."""
        for i, (t, x) in enumerate(blocks):
            self.publish('contact_velocity', make_block(t, x))
            if friction is not None:
                tf, xf = friction[i]
                self.publish('friction_force', make_block(tf, xf))

    def settle(self, timeout=30):
        """Until the node took every message and the probe got every analysis' outputs."""
        c = self.node.counts
        self.wait(lambda: all(c()[f'{k}.taken'] >= n for k, n in self.sent.items()),
                  timeout, 'the node to take every block')

        def delivered():
            counts = c()
            with self.lock:
                return all(len(self.got[k]) >= counts['contact_velocity.analyses']
                           for k in OUTPUTS if k != 'friction_spectrum') \
                    and len(self.got['friction_spectrum']) >= counts['friction_force.analyses']
        self.wait(delivered, timeout, 'the outputs of every analysis')

    def outputs(self, name):
        with self.lock:
            return list(self.got[name])

    def close(self):
        for s in self.spinners:
            s.close()
        self.node.destroy_node()
        self.probe.destroy_node()


@pytest.fixture
def rig_factory(ros_context):
    rigs = []

    def make(**kw):
        rig = Rig(ros_context, **kw)
        rigs.append(rig)
        return rig
    yield make
    for rig in rigs:
        rig.close()


def rows(msg, label):
    """(row 0, row 1) of a 2-D spectrum/band message, checking the documented layout."""
    dims = msg.layout.dim
    assert [d.label for d in dims] == ['channel', label]
    n = dims[1].size
    assert dims[0].size == 2 and dims[0].stride == 2 * n and dims[1].stride == n
    assert msg.layout.data_offset == 0 and len(msg.data) == 2 * n
    data = np.asarray(msg.data)
    return data[:n], data[n:]


T_OFF_BLOCKS = 30                  # crabbing speed V -> 0 after 30 blocks (t = 0.30006 s)


@pytest.fixture(scope='module')
def fig8b():
    """Blocks of the fig8b run: squeal from rest, V = 0 from block 30 on (core output)."""
    model = build_model(resolve([os.path.join(CONFIG, 'fig8b.yaml')]))
    assert model.time_step == DT
    sim = Simulator(model)
    blocks = [sim.advance(B) for _ in range(T_OFF_BLOCKS)]
    blocks += [sim.advance(B, crabbing_speed=0.0) for _ in range(35)]
    t = np.concatenate([b.t for b in blocks])
    v = np.concatenate([b.velocity for b in blocks])
    t_off = blocks[T_OFF_BLOCKS].t[0]
    # simulated onset, as squeal analyze defines it (half the final amplitude)
    squeal = slice(0, T_OFF_BLOCKS * B)
    comp = A.band_component(v[squeal], 1 / DT, F_SQUEAL)
    amp = math.sqrt(2 * np.mean(comp[T_OFF_BLOCKS * B // 2:] ** 2))
    onset = A.onset_time(t[squeal], A.hilbert_envelope(comp), amp)
    return {'model': model, 'blocks': blocks, 't': t, 'v': v, 't_off': t_off, 'onset': onset}


def offline_frame(run, frame):
    """analyze_frame of exactly the samples the node says it analysed."""
    i0, i1 = round(frame.t_start / DT), round(frame.t_end / DT)
    assert np.isclose(run['t'][i0], frame.t_start) and np.isclose(run['t'][i1], frame.t_end)
    return A.analyze_frame(run['v'][i0:i1 + 1], 1 / DT)


def test_fig8b_frequency_mode_and_squealing_on_off(rig_factory, fig8b):
    rig = rig_factory()
    blocks = fig8b['blocks']
    rig.feed([(b.t, b.velocity) for b in blocks], [(b.t, b.friction_force) for b in blocks])
    rig.settle()
    frames = rig.node.frames()
    t_off, onset = fig8b['t_off'], fig8b['onset']
    assert 0.0 < onset < 0.05                       # the fig8b squeal grows within ~5 ms
    assert len(frames) == 6                         # windows ending at ~0.1, 0.2 … 0.6 s
    assert np.allclose(np.diff([f.t_end for f in frames]), HOP, atol=2 * B * DT)
    squeal = [f for f in frames if f.t_end <= t_off]
    assert len(squeal) == 3
    for f in squeal:
        assert f.frequency_hz == pytest.approx(F_SQUEAL, rel=5e-3)
        assert f.mode == (3, 1)
        assert 85.0 < f.tone_level_db < 97.0       # |v| ~ V = 50 um/s: ~91 dB re 1e-9 m/s
        assert f.t_end - f.t_start == pytest.approx(WINDOW, abs=2 * DT)
        ref = offline_frame(fig8b, f)               # same samples -> same numbers
        assert f.frequency_hz == pytest.approx(ref.frequency_hz, rel=1e-9)
        assert f.prominence_db == pytest.approx(ref.prominence_db, abs=1e-6)
    # squealing: on within 0.2 s of the onset, off within hold + one window of V = 0
    first_on = next(f for f in frames if f.squealing)
    assert first_on.t_end - onset <= 0.2
    first_off = next(f for f in frames if f.t_end > first_on.t_end and not f.squealing)
    assert all(f.squealing for f in frames if first_on.t_end <= f.t_end < first_off.t_end)
    assert first_off.t_end >= t_off + OFF_HOLD                      # the hold is held
    assert first_off.t_end <= t_off + OFF_HOLD + WINDOW + HOP + B * DT
    assert rig.node.squealing is False
    # the topics carry the same verdicts, one message per window
    assert [m.data for m in rig.outputs('squealing')] == [f.squealing for f in frames]
    freqs = [m.data for m in rig.outputs('squeal_frequency')]
    assert freqs[:3] == pytest.approx([f.frequency_hz for f in squeal], rel=1e-12)
    mode_msgs = rig.outputs('squeal_mode')
    assert [list(m.data) for m in mode_msgs[:3]] == [[3, 1]] * 3
    assert mode_msgs[0].layout.dim[0].label == 'm_n'
    levels = [m.data for m in rig.outputs('squeal_level')]
    assert levels[:3] == pytest.approx([f.tone_level_db for f in squeal], abs=1e-9)
    # velocity spectrum: 50 Hz bins in [fmin, fmax], peak at the squeal
    f, L = rows(rig.outputs('spectrum')[1], 'bin')
    assert f[0] >= 100.0 and f[-1] <= 20000.0
    assert np.allclose(np.diff(f), (1 / DT) / round(0.02 / DT))
    assert abs(f[np.argmax(L)] - F_SQUEAL) <= 50.0
    # friction-force spectrum (dB re 1 N^2/Hz): stick/slip makes the force a line spectrum
    # of the squeal frequency and its harmonics (the 2nd is the strongest for fig8b)
    ff, LF = rows(rig.outputs('friction_spectrum')[1], 'bin')
    assert np.array_equal(ff, f)
    floor = np.median(LF)
    near = np.abs(ff - F_SQUEAL) <= 60.0
    assert LF[near].max() > floor + 60.0
    harmonic = ff[np.argmax(LF)] / F_SQUEAL
    assert abs(harmonic - round(harmonic)) * F_SQUEAL <= 60.0 * round(harmonic)
    assert len(rig.outputs('friction_spectrum')) == 6
    # nothing went wrong on the way
    counts = rig.node.counts()
    assert counts['contact_velocity.blocks'] == len(blocks)
    assert all(counts[f'contact_velocity.{k}'] == 0 for k in INVALID_KINDS + ('gap',))


def test_dropped_block_resets_the_window_and_never_spans_the_gap(rig_factory, fig8b):
    rig = rig_factory()
    blocks = fig8b['blocks'][:T_OFF_BLOCKS]
    dropped = 14                                     # t = 0.14003 … 0.15002 s
    kept = [b for i, b in enumerate(blocks) if i != dropped]
    rig.feed([(b.t, b.velocity) for b in kept], [(b.t, b.friction_force) for b in kept])
    rig.settle()
    gap_start, gap_end = blocks[dropped].t[0], blocks[dropped].t[-1]
    counts = rig.node.counts()
    assert counts['contact_velocity.gap'] == 1 and counts['friction_force.gap'] == 1
    frames = rig.node.frames()
    assert frames, 'no analysis at all'
    for f in frames:                                 # no window over the gap
        assert f.t_end < gap_start or f.t_start > gap_end
    after = [f for f in frames if f.t_start > gap_end]
    assert after and gap_end < after[0].t_start <= gap_end + B * DT    # window refilled
    assert after[0].t_end == pytest.approx(gap_end + WINDOW, abs=B * DT)
    for f in after:                                  # the spectrum is still right
        assert f.frequency_hz == pytest.approx(F_SQUEAL, rel=5e-3) and f.mode == (3, 1)
        ref = offline_frame(fig8b, f)
        assert f.frequency_hz == pytest.approx(ref.frequency_hz, rel=1e-9)
        assert f.level_db == pytest.approx(ref.level_db, abs=1e-9)
    assert rig.node.squealing                        # a gap is not a silence
    status = rig.node.diagnostics_status()           # ... and the node says so
    values = {kv.key: kv.value for kv in status.values}
    assert values['contact_velocity gaps'] == '1' and values['contact_velocity resets'] == '1'
    assert status.level == DiagnosticStatus.WARN and 'reset' in status.message


def test_sample_interval_change_resets_and_says_so(rig_factory, capfd):
    rig = rig_factory()
    t1, x1 = tone(int(0.25 / DT), DT, F_SQUEAL, 30e-6, noise=1e-9)
    dt2 = 5e-6
    t2, x2 = tone(int(0.25 / dt2), dt2, F_SQUEAL, 30e-6, t0=t1[-1] + dt2, noise=1e-9, seed=1)
    rig.feed(split(t1, x1) + split(t2, x2, 2000))
    rig.settle()
    counts = rig.node.counts()
    assert counts['contact_velocity.dt_change'] == 1
    assert counts['contact_velocity.gap'] == 0
    frames = rig.node.frames()
    change = t2[0]
    assert all(f.t_end < change or f.t_start >= change for f in frames)
    after = [f for f in frames if f.t_start >= change]
    before = [f for f in frames if f.t_end < change]
    assert len(before) == 2 and len(after) >= 1
    for f in frames:
        assert f.frequency_hz == pytest.approx(F_SQUEAL, rel=1e-3)
        assert f.tone_level_db == pytest.approx(20 * math.log10(30e-6 / 1e-9), abs=0.5)
    assert after[0].t_end - after[0].t_start == pytest.approx(WINDOW, abs=2 * dt2)
    # the last spectrum has the new bins: fs/nperseg = 200 kHz / 4000
    f, _ = rows(rig.outputs('spectrum')[-1], 'bin')
    assert np.allclose(np.diff(f), 50.0)
    rig.node.diagnostics_status()
    time.sleep(0.3)                                  # let the logger flush
    err = capfd.readouterr().err
    assert 'sample interval changed from 6e-06 to 5e-06 s, window reset' in err


def test_band_levels_of_a_synthetic_tone(rig_factory):
    rig = rig_factory(mode_tolerance=0.01)
    t, x = tone(int(0.25 / DT), DT, 6300.0, 1e-6)           # 1e-6 m/s rms = 60 dB
    rig.feed(split(t, x))
    rig.settle()
    msgs = rig.outputs('third_octave_bands')
    assert len(msgs) == 2
    mid, level = rows(msgs[-1], 'band')
    x_band = np.arange(-10, 14)                              # 100 Hz … 20 kHz bands
    assert np.allclose(mid, 1000.0 * 10.0 ** (x_band / 10), rtol=1e-12)
    k = int(np.argmax(level))
    assert mid[k] == pytest.approx(6309.57, abs=0.01)        # nominal 6300 Hz band
    assert level[k] == pytest.approx(60.0, abs=0.5)
    assert np.all(np.delete(level, k) < 30.0)
    assert np.all(np.isfinite(level)) and level.min() >= -300.0
    # the spectrum integrates to the tone's mean square (Parseval, density scaling)
    f, L = rows(rig.outputs('spectrum')[-1], 'bin')
    power = np.sum(10 ** (L / 10) * A.V_REF ** 2) * (f[1] - f[0])
    assert power == pytest.approx(1e-12, rel=0.02)
    assert rig.outputs('squeal_level')[-1].data == pytest.approx(60.0, abs=0.5)
    assert rig.outputs('squeal_frequency')[-1].data == pytest.approx(6300.0, abs=2.0)
    # 6300 Hz is 2.7 % below mode (3,1) (6477 Hz): outside mode_tolerance 1 %
    assert list(rig.outputs('squeal_mode')[-1].data) == [-1, -1]


def test_changing_block_sizes_analyse_the_same_samples(rig_factory):
    rig = rig_factory()
    n = int(0.35 / DT)
    t, x = tone(n, DT, 2500.0, 3e-6, noise=3e-8)
    sizes = np.random.default_rng(3).choice([1, 2, 7, 500, 1667, 4000, 20000], size=n)
    edges = np.concatenate([[0], np.cumsum(sizes)])
    edges = edges[edges < n].tolist() + [n]
    rig.feed([(t[a:b], x[a:b]) for a, b in zip(edges[:-1], edges[1:], strict=False)])
    rig.settle()
    counts = rig.node.counts()
    assert sum(counts[f'contact_velocity.{k}'] for k in
               ('gap', 'misaligned', 'dt_change', 'time_jump_back')) == 0
    frames = rig.node.frames()
    assert len(frames) == 3
    for f in frames:
        i0, i1 = round(f.t_start / DT), round(f.t_end / DT)
        assert i1 - i0 + 1 == round(WINDOW / DT)
        ref = A.analyze_frame(x[i0:i1 + 1], 1 / DT)
        assert f.frequency_hz == pytest.approx(ref.frequency_hz, rel=1e-9)
        assert f.frequency_hz == pytest.approx(2500.0, rel=1e-3)


def test_malformed_blocks_are_counted_not_fatal(rig_factory):
    rig = rig_factory()
    t, x = tone(int(0.25 / DT), DT, 4000.0, 1e-5)
    good = split(t, x)

    def msg(dims, data, offset=0):
        m = Float64MultiArray()
        m.layout.dim = [MultiArrayDimension(label=lab, size=s, stride=st) for lab, s, st in dims]
        m.layout.data_offset = offset
        m.data = [float(v) for v in data]
        return m
    bad = {
        'no_time': msg([('sample', 5, 5)], np.ones(5)),
        'malformed': msg([('channel', 2, 20), ('sample', 10, 10)], np.ones(7)),
        'non_finite': make_block(np.arange(4) * DT, [0.0, np.nan, 0.0, 0.0]),
        'non_monotonic': make_block(np.array([3, 2, 1.0]) * DT, np.zeros(3)),
        'non_uniform': make_block(np.array([0, 1, 3, 4.0]) * DT + 99.0, np.zeros(4)),
    }
    extra = [msg([('a', 1, 8), ('b', 2, 4), ('c', 4, 4)], np.ones(8)), Float64MultiArray()]
    for i, (tb, xb) in enumerate(good):
        rig.publish('contact_velocity', make_block(tb, xb))
        if i % 5 == 2:                               # bad ones between good blocks
            for m in list(bad.values()) + extra:
                rig.publish('contact_velocity', m)
    rig.settle()
    counts = rig.node.counts()
    rounds = sum(1 for i in range(len(good)) if i % 5 == 2)
    assert counts['contact_velocity.malformed'] == 3 * rounds
    for kind in ('no_time', 'non_finite', 'non_monotonic', 'non_uniform'):
        assert counts[f'contact_velocity.{kind}'] == rounds, kind
    assert counts['contact_velocity.blocks'] == len(good)
    assert counts['contact_velocity.gap'] == 0       # bad blocks do not break the window
    assert counts['internal_error'] == 0
    frames = rig.node.frames()
    assert len(frames) == 2 and all(f.frequency_hz == pytest.approx(4000.0, rel=1e-3)
                                    for f in frames)
    assert rig.node.stream_thread_alive
    status = rig.node.diagnostics_status()
    assert status.level == DiagnosticStatus.WARN and 'invalid blocks' in status.message


def test_fmax_above_nyquist_is_clipped_and_reported(rig_factory):
    dt = 1e-4                                        # fs = 10 kHz: top bin 5 kHz
    rig = rig_factory(fmax=20000.0)
    t, x = tone(int(0.25 / dt), dt, 1000.0, 1e-6, noise=1e-10)
    rig.feed(split(t, x, 100))
    rig.settle()
    frames = rig.node.frames()
    limit = 5000.0 / 10 ** 0.1
    assert frames and all(f.fmax_hz == pytest.approx(limit) for f in frames)
    assert frames[-1].frequency_hz == pytest.approx(1000.0, rel=1e-3)
    f, _ = rows(rig.outputs('spectrum')[-1], 'bin')
    assert f[-1] <= limit
    mid, _ = rows(rig.outputs('third_octave_bands')[-1], 'band')
    assert mid[-1] * 10 ** 0.05 <= 5000.0             # every band inside the spectrum
    assert rig.node.counts()['fmax_clipped'] == 1


def test_window_change_and_executor_mode(rig_factory):
    """A running node takes a new window length; stream_thread false uses the executor."""
    rig = rig_factory(stream_thread=False, publish_rate=20.0)
    assert not rig.node.stream_thread_alive
    res = rig.node.set_parameters(params(window_duration=0.05))
    assert res[0].successful, res[0].reason
    t, x = tone(int(0.2 / DT), DT, 3000.0, 1e-6, noise=1e-10)
    rig.feed(split(t, x))
    rig.settle()
    frames = rig.node.frames()
    assert len(frames) >= 3
    for f in frames:
        assert f.t_end - f.t_start == pytest.approx(0.05, abs=2 * DT)
        assert f.frequency_hz == pytest.approx(3000.0, rel=1e-3)
    assert np.allclose(np.diff([f.t_end for f in frames]), 0.05, atol=2 * B * DT)


def test_nonsense_parameters_are_refused_with_a_reason(ros_context):
    node = SpectrumNode(context=ros_context)
    try:
        cases = [
            (params(window_duration=0.01), 'segment_duration'),
            (params(publish_rate=-10.0), 'publish_rate'),
            (params(publish_rate=0.0), 'publish_rate'),
            (params(fmax=50.0), 'fmin'),
            (params(fmin=-1.0), 'fmin'),
            (params(segment_overlap=1.0), 'segment_overlap'),
            (params(detector__off_prominence=20.0), 'on_prominence'),
            (params(detector__off_hold=-0.1), 'detector.off_hold'),
            (params(welch_window='triangle'), 'welch_window'),
            (params(mode_tolerance=0.0), 'mode_tolerance'),
            (params(modes__m=[0, 1]), 'modes.n'),
            (params(disc__inner_radius=0.05), 'disc.inner_radius'),
            (params(wheel_node='no such node!'), 'wheel_node'),
            (params(stream_thread=False), 'stream_thread'),
        ]
        for change, word in cases:
            res = node.set_parameters(change)[0]
            assert not res.successful, change[0].name
            assert word in res.reason, (change[0].name, res.reason)
        assert node.get_parameter('window_duration').value == 0.1     # nothing taken
        assert node.get_parameter('publish_rate').value == 10.0
        for change in (params(window_duration=0.5), params(publish_rate=5),   # int for double
                       params(detector__on_prominence=12.0, detector__off_prominence=8.0),
                       params(fmax=8000.0)):
            res = node.set_parameters_atomically(change)
            assert res.successful, res.reason
        assert node.get_parameter('publish_rate').value == 5.0
    finally:
        node.destroy_node()
    with pytest.raises(ParameterError, match='segment_duration'):
        SpectrumNode(context=ros_context, parameter_overrides=params(segment_duration=0.5))
    with pytest.raises(ParameterError, match='window_duration'):
        SpectrumNode(context=ros_context, parameter_overrides=params(window_duration=-1.0))


def test_modal_set_from_the_same_params_file(ros_context):
    table = os.path.join(CONFIG, 'table1_modes.yaml')
    files = [os.path.join(CONFIG, 'wheel.yaml'), table]
    node = SpectrumNode(context=ros_context,
                        cli_args=['--ros-args'] + sum((['--params-file', f] for f in files), []))
    try:
        ref = build_model(resolve(files)).modes
        assert node.modes.labels == ref.labels
        assert np.array_equal(node.modes.frequency_hz, ref.frequency_hz)
        assert node.modes.frequency_hz[3] == 6482.0                     # Table 1, not disc
        assert node.modes_source == 'own parameters'
    finally:
        node.destroy_node()


def test_modal_set_from_the_wheel_parameter_service(ros_context, rig_factory):
    wheel = Node('fake_wheel', context=ros_context)     # stands in for the wheel node
    wheel.declare_parameter('modes.source', 'table')
    wheel.declare_parameter('modes.m', [2, 3])
    wheel.declare_parameter('modes.n', [1, 1])
    wheel.declare_parameter('modes.frequency_hz', [3650.0, 6000.0])
    wheel.declare_parameter('modes.loss_factor', [0.01])
    wheel.declare_parameter('modes.g_imag', [1e-6, 1e-6])
    wheel.declare_parameter('friction.gamma', 15000.0)      # read: the growth rates
    rig = None
    try:
        rig = rig_factory(wheel_node='fake_wheel', extra_nodes=[wheel])
        node = rig.node
        rig.wait(lambda: node.modes_source == 'node /fake_wheel', 20, 'the modal set')
        assert node.modes.labels == [(2, 1), (3, 1)]
        assert np.array_equal(node.modes.frequency_hz, [3650.0, 6000.0])
        t, x = tone(int(0.15 / DT), DT, 6000.0, 1e-6, noise=1e-10)
        rig.feed(split(t, x))
        rig.settle()
        assert node.frames()[-1].mode == (3, 1)      # 7 % from the own (3,1): only via wheel
        # a change on the wheel reaches the spectrum node (parameter event -> re-read)
        wheel.set_parameters([Parameter('modes.frequency_hz', value=[3650.0, 6100.0])])
        rig.wait(lambda: node.modes.frequency_hz[1] == 6100.0, 20, 'the changed modal set')
    finally:
        if rig is not None:
            rig.ex_probe.remove_node(wheel)
        wheel.destroy_node()


def test_an_absent_wheel_node_does_not_block(rig_factory):
    c0 = time.monotonic()
    rig = rig_factory(wheel_node='nobody')
    assert time.monotonic() - c0 < 15
    t, x = tone(int(0.15 / DT), DT, 6460.0, 1e-6, noise=1e-10)
    rig.feed(split(t, x))
    rig.settle()
    node = rig.node
    assert node.frames()[-1].mode == (3, 1)           # own (default) modal set meanwhile
    assert node.modes_source == 'own parameters (waiting for /nobody)'
    rig.wait(lambda: node.counts()['wheel_node.unavailable'] >= 1, 10, 'a retry')
