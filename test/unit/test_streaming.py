"""Streamed simulate: run files bit for bit, bounded analysis, WAV and plots from the
stream, a divergence stop."""
import json

import numpy as np
import pytest

from squeal_ros.analysis.stream import StreamAnalyzer
from squeal_ros.analysis.verdict import analyze_run, run_summary
from squeal_ros.cli import main
from squeal_ros.io.runfile import RunWriter, open_run
from squeal_ros.model.iteration import simulate
from squeal_ros.runs.pipeline import stream_run

from helpers import case_model, config


def test_streamed_file_equals_in_memory_run_bit_for_bit(tmp_path):
    model = case_model('fig8b.yaml', observers__radius=[0.03], observers__angle=[0.7])
    samples = int(round(0.12 / model.time_step))
    ref = simulate(model, 0.12)
    path = tmp_path / 'run.h5'
    out = stream_run(model, samples, chunk=7777, writer=RunWriter(path, model, samples))
    assert out.samples == samples
    with open_run(path) as run:
        assert np.array_equal(run.velocity[:], ref.velocity)
        assert np.array_equal(run.friction_force[:], ref.friction_force)
        assert np.array_equal(run._f['observer_velocity'][:], ref.observer_velocity)
        assert np.array_equal(run.time(), ref.t)           # t0 + k dt, not stored
        assert 'time' not in run._f
        assert run.modes.labels == model.modes.labels
        assert run.params['friction.gamma'] == model.params['friction.gamma']


def test_streamed_verdict_equals_in_memory_verdict():
    model = case_model('fig8b.yaml')
    ref = simulate(model, 0.2)
    expected = run_summary(ref.t, ref.velocity, ref.friction_force, model)
    got = stream_run(model, len(ref.t), chunk=5000).summary
    for key, value in expected.items():
        if key != 'duration_s':        # streamed: samples * dt, the simulated time
            assert got[key] == value, key
    assert got['duration_s'] == len(ref.t) * model.time_step
    assert got['status'] == 'squeal' and got['divergences'] == 0


def test_long_run_verdict_from_head_and_tail_matches_whole_record():
    """A run longer than the head is judged from head + tail; same numbers as in memory."""
    model = case_model('fig8b.yaml')
    ref = simulate(model, 0.3)
    whole = analyze_run(ref.t, ref.velocity, ref.friction_force, model.modes)
    sa = StreamAnalyzer(model.time_step, model.modes, head_duration=0.1)
    for i in range(0, len(ref.t), 3000):
        sa.feed(ref.velocity[i:i + 3000], ref.friction_force[i:i + 3000])
    assert not sa.held_whole and sa.n_head < len(ref.t)
    got = sa.verdict()
    # the final window holds the same samples: the same spectrum numbers (to FFT rounding)
    assert got.frequency_hz == pytest.approx(whole.frequency_hz, rel=1e-13)
    assert got.level_db == pytest.approx(whole.level_db, rel=1e-13)
    assert got.prominence_db == pytest.approx(whole.prominence_db, rel=1e-12)
    assert got.mode == whole.mode == (3, 1)
    assert got.final_peak_velocity == whole.final_peak_velocity
    assert got.run_peak_velocity == whole.run_peak_velocity
    assert got.run_peak_time_s == whole.run_peak_time_s
    assert got.final_amplitude == pytest.approx(whole.final_amplitude, rel=1e-3)
    assert got.onset_time_s == pytest.approx(whole.onset_time_s, abs=2 * model.time_step)
    assert got.growth_rate_per_s == pytest.approx(whole.growth_rate_per_s, rel=0.02)
    assert got.mean_friction_force == pytest.approx(whole.mean_friction_force, rel=1e-12)


def test_analyzer_memory_does_not_grow_with_the_run():
    sa = StreamAnalyzer(6e-6, head_duration=0.01)
    block = np.sin(np.arange(65536) * 0.1) * 1e-5
    for _ in range(50):                                     # 3.3 M samples
        sa.feed(block, block)
    kept = sum(c[0].size for c in sa._tail)
    assert sa.samples == 50 * 65536
    assert kept < sa.n_tail + 65536 and sa._head_v.size == sa.n_head


def test_run_file_holds_16_bytes_per_sample(tmp_path):
    from squeal_ros.io.runfile import CHUNK
    model = case_model('fig8b.yaml')
    sizes = {}
    for chunks in (4, 12):           # whole HDF5 chunks: no partly filled last chunk
        samples = chunks * CHUNK
        path = tmp_path / f'run{chunks}.h5'
        stream_run(model, samples, writer=RunWriter(path, model, samples))
        sizes[samples] = path.stat().st_size
    (n1, s1), (n2, s2) = sorted(sizes.items())
    # v and F, float64: 16 B, plus the HDF5 chunk index (about 130 B per 512 kB chunk)
    assert 16.0 <= (s2 - s1) / (n2 - n1) <= 16.0 * 1.0005
    assert s1 - 16 * n1 < 64 * 1024                 # params, modes, index: a fixed few kB


@pytest.mark.parametrize('samples', [1000, 166_667, 5 * (1 << 16) + 17])
def test_a_run_of_any_length_stores_no_padding_chunk(tmp_path, samples):
    # HDF5 stores a partly filled last chunk whole: the chunk length follows the run
    import h5py
    model = case_model('fig8b.yaml')
    path = tmp_path / 'run.h5'
    stream_run(model, samples, writer=RunWriter(path, model, samples))
    with h5py.File(path, 'r') as f:
        assert f['velocity'].shape == (samples,)
        for name in ('velocity', 'friction_force'):
            assert f[name].id.get_storage_size() <= 8 * samples * (1 + 1e-4)


def test_divergence_stop_leaves_a_valid_file_and_one_line(tmp_path, capsys):
    path = tmp_path / 'div.h5'
    code = main(['simulate', '--params-file', config('fig7c.yaml'), '-p',
                 'divergence_policy:=stop', '--duration', '0.2', '--out', str(path), '--json'])
    out, err = capsys.readouterr()
    assert code == 0
    assert len(err.strip().splitlines()) == 1 and 'stopped at the first divergence' in err
    summary = json.loads(out)
    assert summary['status'] == 'diverged' and summary['squeal'] is False
    with open_run(path) as run:
        assert run.status == 'stopped' and run.samples == summary['samples'] > 0
        assert run.divergences.size == 1


def test_wav_stream_equals_whole_record_resampling(tmp_path):
    from scipy.io import wavfile

    from squeal_ros.io.audio import write_wav
    from squeal_ros.io.wav_stream import WavStream
    model = case_model('fig8b.yaml')
    run = simulate(model, 0.15)
    whole, streamed = tmp_path / 'whole.wav', tmp_path / 'streamed.wav'
    write_wav(whole, run.velocity, 1 / model.time_step)
    ws = WavStream(streamed, 1 / model.time_step)
    for i in range(0, len(run.t), 4321):
        ws.append(type('B', (), {'velocity': run.velocity[i:i + 4321]}))
    ws.close()
    r1, a = wavfile.read(whole)
    r2, b = wavfile.read(streamed)
    assert r1 == r2 == 48000 and a.shape == b.shape
    assert np.max(np.abs(a.astype(int) - b.astype(int))) <= 1
    assert not (tmp_path / 'streamed.wav.part').exists()


def test_plot_of_a_long_run_is_drawn_from_the_stream(tmp_path):
    from PIL import Image

    from squeal_ros.io.stream_plot import PlotDigest, plot_stream
    model = case_model('fig8b.yaml')
    samples = int(round(0.3 / model.time_step))
    sa = StreamAnalyzer(model.time_step, model.modes, head_duration=0.05)
    digest = PlotDigest(samples, model.time_step)
    stream_run(model, samples, analyzer=sa, sinks=(digest,))
    assert not sa.held_whole and len(digest.columns) == digest.starts.size
    t, v, F = digest.overview()
    ref = simulate(model, 0.3)
    assert v.max() == ref.velocity.max() and v.min() == ref.velocity.min()
    png = tmp_path / 'long.png'
    plot_stream(png, sa, digest, modes=model.modes, title='squeal: test')
    assert Image.open(png).text['Title'] == 'squeal: test'


def test_blockwise_envelope_equals_the_whole_record_one():
    from squeal_ros.analysis.transients import (
        band_component,
        band_component_envelope,
        hilbert_envelope,
    )
    fs = 1 / 6e-6
    t = np.arange(1_200_000) / fs
    x = 1e-5 * np.exp(-((t - 3.0) / 1.5) ** 2) * np.sin(2 * np.pi * 6460 * t) \
        + 1e-7 * np.sin(2 * np.pi * 3600 * t)
    comp, env = band_component_envelope(x, fs, 6460, block=1 << 18)     # 5 blocks
    whole = band_component(x, fs, 6460)
    assert np.max(np.abs(comp - whole)) < 1e-9 * np.max(np.abs(whole))
    inner = slice(2000, -2000)            # the whole-record envelope's own end effects
    ref = hilbert_envelope(whole)
    # the Hilbert kernel's 1/t tail: ~1/(2 pi f0 margin dt) of the local amplitude
    assert np.max((np.abs(env - ref) / ref)[inner]) < 1e-4


def test_store_time_writes_the_time_column(tmp_path, capsys):
    path = tmp_path / 't.h5'
    assert main(['simulate', '--duration', '0.05', '--out', str(path), '--store-time']) == 0
    with open_run(path) as run:
        assert np.array_equal(run._f['time'][:], run.time())
