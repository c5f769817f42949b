"""The view's core pieces without ROS: live resampling, plot decimation, the layout."""
import json
import os

import numpy as np
import pytest

from squeal_ros.io.foxglove_channels import CHANNELS, spectrogram_rgb
from squeal_ros.io.foxglove_layout import build_layout, layout_text, panel_topics
from squeal_ros.live.live_audio import AudioPackets, StreamResampler, resample_reference, to_pcm16
from squeal_ros.live.plot_decimation import MinMaxDecimator

from helpers import ROOT

DT = 6e-6


def _blocks(n, sizes):
    """Split range(n) into consecutive blocks of the given (cycled) sizes."""
    out, a, i = [], 0, 0
    while a < n:
        b = min(n, a + sizes[i % len(sizes)])
        out.append((a, b))
        a, i = b, i + 1
    return out


def _stream(r, x, sizes, k_first=0):
    ys, j0s = [], []
    for a, b in _blocks(x.size, sizes):
        j0, y, restarted = r.push(k_first + a, x[a:b])
        assert not restarted
        if y.size:
            j0s.append(j0)
            ys.append(y)
    for (j, y), j_next in zip(zip(j0s, ys, strict=False), j0s[1:], strict=False):
        assert j + y.size == j_next, 'outputs not consecutive'
    return j0s[0], np.concatenate(ys)


@pytest.mark.parametrize('dt, fs', [(6e-6, 48000), (7.3e-6, 48000), (2.5e-5, 48000),
                                    (6e-6, 44100)])
def test_resampler_equals_the_direct_formula_and_does_not_depend_on_blocks(dt, fs):
    rng = np.random.default_rng(1)
    n = int(0.05 / dt)
    t = np.arange(n) * dt
    x = np.sin(2 * np.pi * 3100 * t) + 0.3 * rng.standard_normal(n)
    j0, y1 = _stream(StreamResampler(dt, fs), x, [1667])
    _, y2 = _stream(StreamResampler(dt, fs), x, [1, 7, 500, 33, 2048])
    m = min(y1.size, y2.size)
    assert np.array_equal(y1[:m], y2[:m]), 'block boundaries changed the output'
    ref = resample_reference(x, 0, dt, fs, j0, m)
    assert np.max(np.abs(y1[:m] - ref)) < 1e-6 * np.max(np.abs(ref))
    # the outputs lag the input by L·Δt only: nearly all of 0.05 s is out
    assert 0 <= 0.05 * fs - y1.size <= StreamResampler(dt, fs).latency * fs + 2


def test_pitch_gain_and_anti_aliasing_at_6_us():
    n = int(0.3 / DT)
    t = np.arange(n) * DT
    f_tone, f_alias = 6459.9, 40000.0               # 40 kHz would alias to 8 kHz
    _, y = _stream(StreamResampler(DT, 48000), np.sin(2 * np.pi * f_tone * t)
                   + np.sin(2 * np.pi * f_alias * t), [1667])
    tau = np.arange(y.size) / 48000
    mid = slice(200, -200)
    err = y[mid] - np.sin(2 * np.pi * f_tone * tau[mid])
    # the tone in phase at unit gain over 0.3 s (so its pitch is exact) and the 40 kHz
    # component gone (> 60 dB down)
    assert np.max(np.abs(err)) < 1e-3


def test_a_gap_restarts_the_audio_at_the_new_time():
    r = StreamResampler(DT, 48000)
    r.push(0, np.ones(1667))
    j0, y, restarted = r.push(5 * 1667, np.ones(1667))
    assert restarted and j0 == int(np.ceil(5 * 1667 * DT * 48000 - 1e-9))


def test_audio_packets_are_whole_consecutive_and_restart_at_a_gap():
    n = int(0.2 / DT)
    t = np.arange(n) * DT
    x = np.sin(2 * np.pi * 6459.9 * t)
    ap = AudioPackets(960)
    packets = []
    for a, b in _blocks(n, [1667]):
        packets += ap.push(t[a:b], x[a:b])
    assert all(y.size == 960 for _, y in packets)
    assert all(j1 == j0 + 960 for (j0, _), (j1, _) in zip(packets, packets[1:], strict=False))
    _, whole = _stream(StreamResampler(DT, 48000), x, [n])
    joined = np.concatenate([y for _, y in packets])
    assert np.array_equal(joined, whole[:joined.size])
    # a lost block: the rest goes out as a short packet, the stream restarts at the gap
    k = n + 1667
    more = ap.push((k + np.arange(1667)) * DT, np.zeros(1667))
    assert ap.restarts == 1 and more[0][1].size < 960
    assert more[0][0] == packets[-1][0] + 960


def test_pcm16_scale_and_clipping():
    pcm, clipped = to_pcm16(np.array([0.0, 0.5e-4, -1e-4, 3e-4]), 1e-4)
    assert np.frombuffer(pcm, '<i2').tolist() == [0, 16384, -32767, 32767] and clipped == 1


def test_min_max_decimation_keeps_every_extreme_and_ignores_block_cuts():
    rng = np.random.default_rng(2)
    n = 100_003
    t = np.arange(n) * DT
    x = np.sin(2 * np.pi * 6460 * t) * np.exp(3 * t) + 0.01 * rng.standard_normal(n)

    def run(sizes, bucket=167):
        d = MinMaxDecimator(bucket)
        parts = [d.push(a, t[a:b], x[a:b]) for a, b in _blocks(n, sizes)]
        parts.append(d.flush())
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    t1, x1 = run([1667])
    t2, x2 = run([1, 1000, 17, 3000])
    assert np.array_equal(t1, t2) and np.array_equal(x1, x2)
    assert np.all(np.diff(t1) > 0)
    k = np.rint(t1 / DT).astype(int)
    assert np.array_equal(x1, x[k]), 'points are samples with their own times'
    for b0 in range(0, n, 167):                   # min and max of every bucket are kept
        seg = x[b0:b0 + 167]
        inside = x1[(k >= b0) & (k < b0 + 167)]
        assert inside.max() == seg.max() and inside.min() == seg.min()
    assert x1.size <= 2 * (n // 167 + 1)


def test_spectrogram_image_orientation():
    cols = [np.array([0.0, 10.0, 80.0]), np.array([80.0, 0.0, 0.0])]
    lut = np.stack([np.arange(256)] * 3, axis=1).astype(np.uint8)
    img = spectrogram_rgb(cols, 4, 80.0, lut)
    assert img.shape == (3, 4, 3)
    assert img[0, 2, 0] == 255 and img[2, 3, 0] == 255    # top row = highest frequency
    assert np.all(img[:, :2] == 0)                          # not yet filled: black


def test_shipped_layout_is_the_generated_one_and_reads_only_view_channels():
    with open(os.path.join(ROOT, 'config', 'foxglove_layout.json'), encoding='utf-8') as fh:
        shipped = fh.read()
    assert shipped == layout_text(), 'config/foxglove_layout.json is stale: run make layout'
    layout = json.loads(shipped)
    assert set(layout) >= {'configById', 'layout', 'globalVariables', 'userNodes'}
    assert panel_topics(layout) <= {f'/{name}' for name in CHANNELS}
    assert {'/audio', '/spectrogram', '/contact_velocity', '/spectrum', '/squealing',
            '/sound_level_a'} <= panel_topics(layout)

    def leaves(node):
        if isinstance(node, str):
            return [node]
        return leaves(node['first']) + leaves(node['second'])
    assert sorted(leaves(layout['layout'])) == sorted(layout['configById'])
    # the A-weighted level has its own plot over time, in one split with the squeal level's

    def splits(node):
        if isinstance(node, str):
            return []
        return [node] + splits(node['first']) + splits(node['second'])
    panel = layout['configById']['Plot!soundlevel']
    assert [p['value'] for p in panel['paths']] == ['/sound_level_a.data']
    assert panel['xAxisVal'] == 'timestamp' and 'dB(A)' in panel['paths'][0]['label']
    assert ('Plot!squeal', 'Plot!soundlevel') in \
        [(s['first'], s['second']) for s in splits(layout['layout'])]
    ns = build_layout('/bogie1/wheel_l')
    assert panel_topics(ns) == {'/bogie1/wheel_l' + t for t in panel_topics(layout)}
    plot = layout['configById']['Plot!velocity']
    assert plot['xAxisVal'] == 'custom' and plot['xAxisPath']['value'] == \
        '/contact_velocity.t[:]' and plot['paths'][0]['value'] == '/contact_velocity.v[:]'


def test_a_host_beyond_loopback_is_recognised_for_the_warning():
    """The view warns when it would serve beyond this machine (checked without binding)."""
    from squeal_ros.nodes.view_server import is_loopback as _is_loopback
    for host in ('127.0.0.1', '127.0.0.2', '::1', 'localhost'):
        assert _is_loopback(host), host
    for host in ('0.0.0.0', '::', '192.168.1.5', 'no-such-host.invalid'):
        assert not _is_loopback(host), host


def test_plot_series_gathers_the_decimated_points_and_restarts_on_a_new_time_step():
    from squeal_ros.live.plot_series import PlotSeries
    n = 20_000
    t = np.arange(n) * DT
    x = np.sin(2 * np.pi * 6460 * t)
    series = PlotSeries()
    for a, b in _blocks(n, [1667]):
        series.push(t[a:b], x[a:b], 1e-3)
    got = series.take()
    ref = MinMaxDecimator(max(1, round(1e-3 / DT)))
    want = ref.push(0, t, x)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert series.take() is None and series.blocks == len(list(_blocks(n, [1667])))
    # a new time step: the points pending in the old decimator come out, a new one starts
    t2 = t[-1] + DT + np.arange(1000) * 2 * DT
    series.push(t2, np.cos(t2), 1e-3)
    tail = ref.flush()
    got = series.take()
    assert np.array_equal(got[0][:tail[0].size], tail[0]) and series.dt == pytest.approx(2 * DT)


def test_spectrum_parameter_change_is_checked_without_ros():
    from squeal_ros.live.spectrum_report import check_update
    from squeal_ros.live.spectrum_stream import node_specs
    values = {s.name: s.default for s in node_specs()}
    reason, merged, modes = check_update(values, {'stream_thread': not values['stream_thread']})
    assert reason.startswith('stream_thread: read only') and merged is values and modes is None
    reason, merged, modes = check_update(values, {'modes.loss_factor': [0.01]})
    assert reason is None and merged['modes.loss_factor'] == [0.01]
    assert np.allclose(modes.loss_factor, 0.01)
