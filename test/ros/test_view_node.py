"""The ``view`` node seen from an independent Foxglove WebSocket client.

Wheel, spectrum node and view run in-process, each on its own executor thread, in
the test's own DDS domain; the view serves on 127.0.0.1 with port 0 (a free port
the OS picks, so parallel suites never collide).  The client
(test/foxglove_ws_client.py) is the test's own implementation of the protocol."""
import threading
import time

import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from scipy import signal
from std_msgs.msg import Float64, Float64MultiArray

from squeal_ros.io.foxglove_channels import CHANNELS
from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.spectrum import SpectrumNode
from squeal_ros.nodes.view import BLOCK_QOS, SPECTRUM_QOS, ViewNode
from squeal_ros.nodes.wheel import WheelNode

from foxglove_ws_client import FoxgloveClient, stalled_client
from helpers import Spinner

DT = 6e-6


F_SQUEAL = 6459.9          # wheel.yaml defaults: mode (3, 1) (README, squeal simulate)


#: `squeal simulate --params-file config/wheel.yaml --duration 1 --json`: sound_level_dba
#: (final window, modes added in power; the spectrum node's summed signal differs by 0.06 dB)
L_A_DEFAULT = -2.14


L_P_DEFAULT = -1.93        # same run: sound_pressure_level_db [dB re 20 uPa]


class Rig:
    """wheel + spectrum + view (+ a ROS probe of contact_velocity and sound_level_a), each
    spun on a thread."""

    def __init__(self, ctx, view_params=(), wheel_params=()):
        self.v_blocks = []
        self.la = []                 # the spectrum node's sound_level_a, as ROS delivers it
        self.lock = threading.Lock()
        self.wheel = WheelNode(context=ctx, autostart=False,
                               parameter_overrides=list(wheel_params))
        self.spectrum = SpectrumNode(context=ctx)
        self.view = ViewNode(context=ctx, parameter_overrides=[
            Parameter('port', value=0), *view_params])
        self.probe = Node('probe', context=ctx)
        self.probe.create_subscription(Float64MultiArray, 'contact_velocity', self._v,
                                       BLOCK_QOS)
        self.probe.create_subscription(Float64, 'sound_level_a', self._la, SPECTRUM_QOS)
        self.nodes = [self.wheel, self.spectrum, self.view, self.probe]
        self.spinners = []
        for n in self.nodes:
            ex = SingleThreadedExecutor(context=ctx)
            ex.add_node(n)
            self.spinners.append(Spinner(ex))
        self.url = f'ws://127.0.0.1:{self.view.port}'

    def _v(self, msg):
        t, x = read_block(msg)
        with self.lock:
            self.v_blocks.append((t.copy(), x.copy()))

    def _la(self, msg):
        with self.lock:
            self.la.append(msg.data)

    def start(self):
        deadline = time.monotonic() + 10
        while (self.wheel._pub_v.get_subscription_count() < 3
               or self.spectrum._pub_la.get_subscription_count() < 2) \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        self.wheel.start()

    def close(self):
        for sp in self.spinners:
            sp.close()
        for n in self.nodes:
            n.destroy_node()


@pytest.fixture
def rig(ros_context):
    made = []

    def make(**kw):
        r = Rig(ros_context, **kw)
        made.append(r)
        return r
    yield make
    for r in made:
        r.close()


def test_every_channel_is_listed_subscribed_and_decoded(rig):
    r = rig()
    client = FoxgloveClient(r.url)
    try:
        topics = client.topics()
        assert set(topics) == {f'/{name}' for name in CHANNELS}
        assert topics['/audio']['schemaName'] == 'foxglove.RawAudio'
        assert topics['/spectrogram']['schemaName'] == 'foxglove.RawImage'
        assert topics['/contact_velocity']['encoding'] == 'json'
        client.subscribe(sorted(topics))
        r.start()
        assert client.pump(lambda: all(client.messages.get(t) for t in topics), 30), \
            f'no messages on {[t for t in topics if not client.messages.get(t)]}'
        client.pump(timeout=1.5)      # a full second of squeal after the onset
        # plots: decimated, times increasing, x-axis in the message
        for topic, field in (('/contact_velocity', 'v'), ('/friction_force', 'F')):
            msgs = client.decoded(topic)
            t = np.concatenate([m['t'] for m in msgs])
            x = np.concatenate([m[field] for m in msgs])
            assert t.size == x.size and np.all(np.diff(t) > 0), topic
            assert np.all(np.isfinite(x))
            span = t[-1] - t[0]
            assert t.size < 2.5 * span / 1e-3 + 10, 'min/max decimation: 2 points per ms'
        # the envelope of the squeal survives decimation: plot max = stream max
        with r.lock:
            blocks = list(r.v_blocks)
        t_last = np.concatenate([m['t'] for m in client.decoded('/contact_velocity')])[-1]
        v_stream = np.concatenate([x for t, x in blocks if t[-1] <= t_last])
        v_plot = np.concatenate([m['v'] for m in client.decoded('/contact_velocity')])
        assert np.max(v_plot) == pytest.approx(np.max(v_stream), rel=1e-6)   # 7 digits
        # spectrum: peak at the squeal frequency
        spec = client.decoded('/spectrum')[-1]
        f, level = np.array(spec['freq_hz']), np.array(spec['level_db'])
        f_peak = f[np.argmax(level)]
        f_squeal = client.decoded('/squeal_frequency')[-1]['data']
        assert abs(f_peak - f_squeal) <= 1.5 * (f[1] - f[0])
        assert f_squeal == pytest.approx(F_SQUEAL, rel=0.005)
        # the friction force's spectrum: lines at the squeal frequency and its harmonics,
        # the highest at 2 f (stick-slip: the force is far from a sine; scipy's Welch of
        # the offline default run: 2 f at -29.5 dB, f at -35.1 dB, 3 f at -33.0 dB)
        fspec = client.decoded('/friction_spectrum')[-1]
        ff, f_level = np.array(fspec['freq_hz']), np.array(fspec['level_db'])
        assert ff.size == f_level.size > 100 and np.all(np.isfinite(f_level))
        df = ff[1] - ff[0]
        assert abs(ff[np.argmax(f_level)] - 2 * f_squeal) <= 1.5 * df
        near = np.abs(ff - f_squeal) <= 10 * df
        assert abs(ff[near][np.argmax(f_level[near])] - f_squeal) <= 1.5 * df
        assert client.decoded('/squealing')[-1] == {'data': True, 'state': 'squeal'}
        assert client.decoded('/squeal_mode')[-1] == {'m': 3, 'n': 1}
        assert client.decoded('/squeal_level')[-1]['data'] > 60
        # the A-weighted level: the spectrum node's own values, in order, none lost or
        # altered (JSON keeps a float's 17 digits), and the offline run's figure
        la = [m['data'] for m in client.decoded('/sound_level_a')]
        with r.lock:
            la_ros = list(r.la)
        assert len(la) >= 10 and la == la_ros[:len(la)], (la[-3:], la_ros[-3:])
        assert la[-1] == pytest.approx(L_A_DEFAULT, abs=0.3)
        bands = client.decoded('/third_octave_bands')[-1]
        assert len(bands['freq_hz']) == len(bands['level_db']) > 5
        # spectrogram: rgb8, brightest row of the newest column at the squeal frequency
        img = client.decoded('/spectrogram')[-1]
        assert img.encoding == 'rgb8' and img.step == 3 * img.width
        pix = np.frombuffer(img.data, np.uint8).reshape(img.height, img.width, 3)
        assert img.height == f.size
        row = int(np.argmax(pix[:, -1, :].astype(int).sum(axis=1)))
        assert abs(f[::-1][row] - f_squeal) <= 1.5 * (f[1] - f[0])
        audio = client.decoded('/audio')[-1]
        assert (audio.format, audio.sample_rate, audio.number_of_channels) == \
            ('pcm-s16', 48000, 1)
    finally:
        client.close()


def test_audio_is_48k_continuous_and_the_resampled_stream(rig):
    r = rig()
    client = FoxgloveClient(r.url)
    try:
        client.subscribe(['/audio'])
        # subscribed before the stream starts, so the client gets the audio of all of it
        assert client.pump(lambda: r.view._channels['audio'].has_sinks(), 10)
        r.start()
        assert client.pump(lambda: r.v_blocks and r.v_blocks[-1][0][-1] >= 4.0, 60), \
            '4 s of stream'
        r.wheel.stop()                                # the stream ends here ...
        n = 0
        while client.pump(lambda n=n: len(client.messages.get('/audio', [])) > n, 1.0):
            n = len(client.messages['/audio'])        # ... and its audio drains
    finally:
        client.close()
    msgs = client.decoded('/audio')
    assert {(m.format, m.sample_rate, m.number_of_channels) for m in msgs} == \
        {('pcm-s16', 48000, 1)}
    j = [round((m.timestamp.seconds + m.timestamp.nanos * 1e-9) * 48000) for m in msgs]
    pcm = [np.frombuffer(m.data, '<i2').astype(float) for m in msgs]
    # consecutive messages join without a missing or repeated sample
    for a in range(1, len(msgs)):
        assert j[a] == j[a - 1] + pcm[a - 1].size, f'audio gap before message {a}'
    y = np.concatenate(pcm) / 32767 * r.view.get_parameter('audio_full_scale').value
    # the same stretch of the wheel's stream, resampled offline by scipy (36/125 exactly)
    with r.lock:
        blocks = list(r.v_blocks)
    t = np.concatenate([b[0] for b in blocks])
    v = np.concatenate([b[1] for b in blocks])
    assert np.all(np.abs(np.diff(t) - DT) < 1e-9), 'probe lost a block'
    assert round(t[0] / DT) == 0 and j[0] == 0, 'stream and audio from the first sample'
    # the rate: samples received against the stream's own sim-time span (not the audio's
    # timestamps); the tail not yet sent is less than one message + the kernel's reach
    n_audio = sum(p.size for p in pcm)
    assert n_audio == pytest.approx(48000 * (t[-1] - t[0]), rel=0.01), (n_audio, t[-1])
    # scipy's polyphase resampler (factor 36/125 exactly for 6 us -> 48 kHz) from a probe
    # sample whose time is on the 48 kHz grid (every 125th sample: 125 x 6 us = 36/48000 s)
    k0 = int(round(t[0] / DT))
    skip = (-k0) % 125
    ref = signal.resample_poly(v[skip:], 36, 125)
    j_ref = round((k0 + skip) * DT * 48000) + np.arange(ref.size)
    common, ia, ir = np.intersect1d(j[0] + np.arange(y.size), j_ref, return_indices=True)
    keep = slice(200, -200)                      # away from both ends of the oracle
    ia, ir = ia[keep], ir[keep]
    assert ia.size > 96000
    amp = np.max(np.abs(ref[ir]))
    err = np.abs(y[ia] - ref[ir])
    assert err.max() < 0.01 * amp, err.max() / amp
    # at the joins of the messages in particular (a click would show there)
    joins = np.cumsum([p.size for p in pcm])[:-1]
    at = np.isin(ia, np.concatenate([joins - 1, joins]))
    assert at.sum() > 50 and err[at].max() < 0.01 * amp
    ya = y[ia]
    # pitch preserved: the audio's tone is the stream's tone
    spec = np.abs(np.fft.rfft(ya * np.hanning(ya.size), 8 * ya.size))
    f_audio = np.fft.rfftfreq(8 * ya.size, 1 / 48000)[np.argmax(spec)]
    assert f_audio == pytest.approx(F_SQUEAL, rel=2e-4)


def test_audio_can_play_the_sound_pressure(rig):
    """-p audio_topic:=sound_pressure -p audio_full_scale:=5e-5 (README): the audio is the
    wheel's sound pressure in Pa at the receiver, at the squeal's pitch and level."""
    fs = 5e-5
    r = rig(view_params=[Parameter('audio_topic', value='sound_pressure'),
                         Parameter('audio_full_scale', value=fs)])
    client = FoxgloveClient(r.url)
    try:
        client.subscribe(['/audio'])
        assert client.pump(lambda: r.view._channels['audio'].has_sinks(), 10)
        r.start()
        assert client.pump(lambda: sum(len(m) for _, m in client.messages.get('/audio', []))
                           >= 2 * 48000 * 1.5, 60), '1.5 s of audio'
    finally:
        client.close()
    msgs = client.decoded('/audio')
    y = np.concatenate([np.frombuffer(m.data, '<i2').astype(float) for m in msgs]) / 32767 * fs
    tail = y[24000:]                              # after 0.5 s: the limit cycle
    l_p = 20 * np.log10(np.sqrt(np.mean(tail ** 2)) / 20e-6)
    assert l_p == pytest.approx(L_P_DEFAULT, abs=0.2), 'not the pressure in Pa'
    assert 0.3 * fs < np.max(np.abs(tail)) < 0.7 * fs and \
        r.view.counts()['audio_clipped_samples'] == 0, 'about -6.8 dBFS at 5e-5 Pa'
    spec = np.abs(np.fft.rfft(tail * np.hanning(tail.size), 8 * tail.size))
    assert np.fft.rfftfreq(8 * tail.size, 1 / 48000)[np.argmax(spec)] == \
        pytest.approx(F_SQUEAL, rel=2e-4)


def test_parameters_panel_reads_and_sets_the_wheel(rig):
    r = rig()
    client = FoxgloveClient(r.url)
    try:
        assert 'parameters' in client.server_info['capabilities']
        params = {p['name']: p for p in client.get_parameters([])}
        assert params['/wheel.friction.gamma']['type'] == 'float64'
        gamma = params['/wheel.friction.gamma']['value']
        assert gamma == r.wheel.get_parameter('friction.gamma').value
        got = client.set_parameters([{'name': '/wheel.friction.gamma', 'value': gamma * 2,
                                      'type': 'float64'}])
        assert got[0]['value'] == pytest.approx(gamma * 2)
        assert r.wheel.get_parameter('friction.gamma').value == pytest.approx(gamma * 2)
        slope = r.wheel.get_parameter('friction.stick_slope').value
        got = client.set_parameters([{'name': '/wheel.friction.stick_slope', 'value': 1.0,
                                      'type': 'float64'}])
        assert got[0]['value'] == pytest.approx(slope), 'refused: the wheel keeps its value'
        assert r.wheel.get_parameter('friction.stick_slope').value == slope
        assert client.pump(lambda: client.status, 5)
        assert 'friction.stick_slope' in client.status[-1]['message']
        assert 'allowed' in client.status[-1]['message']
    finally:
        client.close()


def test_a_change_made_elsewhere_reaches_the_parameters_panel(rig, ros_context):
    r = rig()
    operator = Node('operator', context=ros_context)
    setp = operator.create_client(SetParameters, '/wheel/set_parameters')
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(operator)
    spinner = Spinner(ex)
    client = FoxgloveClient(r.url)
    try:
        assert setp.wait_for_service(timeout_sec=10)
        name = '/wheel.friction.gamma'
        client.subscribe_parameter_updates([name])
        # the server handles one client's requests in order: this reply follows the subscribe
        gamma = client.get_parameters([name])[0]['value']
        assert client.pushed == []
        done = threading.Event()
        future = setp.call_async(SetParameters.Request(parameters=[
            Parameter('friction.gamma', value=gamma * 3).to_parameter_msg()]))
        future.add_done_callback(lambda _: done.set())
        assert done.wait(10) and future.result().results[0].successful
        assert client.pump(lambda: client.pushed, 10), 'no parameterValues from the view'
        assert client.pushed[0] == [{'name': name, 'value': pytest.approx(gamma * 3),
                                     'type': 'float64'}]
        assert r.view.counts()['sdk_warning'] == 0, 'the SDK found fault with the view'
    finally:
        client.close()
        spinner.close()
        operator.destroy_node()


def test_a_client_that_never_reads_stalls_neither_view_nor_wheel(rig):
    r = rig(view_params=[Parameter('client_backlog', value=16)])
    client = FoxgloveClient(r.url)
    stalled = stalled_client('127.0.0.1', r.view.port, list(client.channels))
    try:
        client.subscribe(['/audio'])
        r.start()
        assert client.pump(lambda: client.messages.get('/audio'), 30)
        n0 = len(client.messages['/audio'])
        t0 = time.monotonic()
        client.pump(timeout=6.0)
        wall = time.monotonic() - t0
        got = len(client.messages['/audio']) - n0
        # 20 ms per audio message at real time: the reading client keeps its full rate
        assert got >= 0.8 * wall / 0.02, (got, wall)
        assert r.view.counts()['client_outbox_full_reports'] >= 1
        assert 'client_outbox_full_reports' in r.view.diagnostics_status().message
        assert r.wheel.counts()['overrun'] <= 2
    finally:
        stalled.close()
        client.close()


def test_view_follows_its_namespace(ros_context):
    view = ViewNode(context=ros_context, parameter_overrides=[Parameter('port', value=0)],
                    cli_args=['--ros-args', '-r', '__ns:=/bogie1/wheel_l'])
    try:
        client = FoxgloveClient(f'ws://127.0.0.1:{view.port}')
        try:
            assert set(client.topics()) == {f'/bogie1/wheel_l/{name}' for name in CHANNELS}
        finally:
            client.close()
        assert view._bridge.target == '/bogie1/wheel_l/wheel'
        st = view.diagnostics_status()
        kv = {k.key: k.value for k in st.values}
        assert kv['url'] == f'ws://127.0.0.1:{view.port}' and st.message == 'serving'
    finally:
        view.destroy_node()


def test_junk_on_the_inputs_is_counted_and_never_sent(ros_context):
    from std_msgs.msg import Float64, MultiArrayDimension

    from squeal_ros.nodes.blocks import make_block, make_rows
    view = ViewNode(context=ros_context, parameter_overrides=[Parameter('port', value=0)])
    src = Node('junk', context=ros_context)
    pub_v = src.create_publisher(Float64MultiArray, 'contact_velocity', BLOCK_QOS)
    pub_s = src.create_publisher(Float64MultiArray, 'spectrum', 10)
    pub_f = src.create_publisher(Float64, 'squeal_frequency', 10)
    pub_la = src.create_publisher(Float64, 'sound_level_a', 10)
    spinners = []
    for n in (view, src):
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(n)
        spinners.append(Spinner(ex))
    client = FoxgloveClient(f'ws://127.0.0.1:{view.port}')
    try:
        client.subscribe(['/contact_velocity', '/spectrum', '/squeal_frequency', '/audio',
                          '/sound_level_a'])
        deadline = time.monotonic() + 10
        while (pub_v.get_subscription_count() < 1 or pub_f.get_subscription_count() < 1
               or pub_la.get_subscription_count() < 1) and time.monotonic() < deadline:
            time.sleep(0.05)
        bad = Float64MultiArray(data=[1.0, 2.0, 3.0])
        bad.layout.dim = [MultiArrayDimension(label='channel', size=2, stride=4),
                          MultiArrayDimension(label='sample', size=2, stride=2)]
        pub_v.publish(bad)                                            # 3 values for 2 x 2
        t = np.arange(100) * DT
        pub_v.publish(make_block(t, np.full(100, np.nan)))            # NaN block
        pub_s.publish(make_rows((np.arange(5.0), np.array([1, 2, np.inf, 4, 5.0])),
                                label='bin'))
        pub_f.publish(Float64(data=float('nan')))
        for junk in (float('nan'), float('inf'), -float('inf')):
            pub_la.publish(Float64(data=junk))
        pub_la.publish(Float64(data=-2.5))                            # a good level
        t2 = (100_000 + np.arange(1000)) * DT                          # a good block
        pub_v.publish(make_block(t2, 1e-5 * np.sin(2 * np.pi * 3000 * t2)))
        assert client.pump(lambda: view.counts()['contact_velocity.invalid'] >= 2
                           and view.counts()['spectrum.invalid'] >= 1
                           and view.counts()['sound_level_a.invalid'] >= 3
                           and client.messages.get('/sound_level_a')
                           and client.messages.get('/squeal_frequency')
                           and client.messages.get('/contact_velocity'), 10), view.counts()
        assert client.decoded('/squeal_frequency')[-1] == {'data': None}
        assert '/spectrum' not in client.messages
        client.pump(timeout=0.3)
        assert client.decoded('/sound_level_a') == [{'data': -2.5}], 'junk level sent'
        assert view.counts()['sound_level_a.invalid'] == 3
        pts = client.decoded('/contact_velocity')
        assert pts and all(np.all(np.isfinite(m['v'])) for m in pts)
        assert view.counts()['internal_error'] == 0
    finally:
        client.close()
        for sp in spinners:
            sp.close()
        view.destroy_node()
        src.destroy_node()
