"""Legibility of the run plot: tick labels, offsets, titles and units say what is drawn."""
import numpy as np

from squeal_ros.io import plotting


def _figure(monkeypatch, tmp_path, t, v, F=None):
    """Draw with plot_run and keep the Figure it saves."""
    from matplotlib.figure import Figure
    saved = {}
    original = Figure.savefig

    def keep(self, *args, **kwargs):
        saved['fig'] = self
        return original(self, *args, **kwargs)
    monkeypatch.setattr(Figure, 'savefig', keep)
    plotting.plot_run(tmp_path / 'run.png', t, v, F)
    fig = saved['fig']
    fig.canvas.draw()
    return fig


def _axes(fig, title_part):
    found = [ax for ax in fig.axes if title_part in ax.get_title()]
    assert found, [ax.get_title() for ax in fig.axes]
    return found[0]


def _late_squeal():
    """A squealing stretch 100 s into a run (ms tick values near 1e5)."""
    t = 100.0 + np.arange(60000) * 6e-6
    v = 5e-5 * np.sin(2 * np.pi * 6460 * t) * np.minimum(1.0, (t - t[0]) / 0.1)
    return t, v, 2000 + 1e3 * v


def test_detail_panels_have_no_offsets_and_no_overlapping_ticks(monkeypatch, tmp_path):
    fig = _figure(monkeypatch, tmp_path, *_late_squeal())
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == '', (ax.get_title(), axis)
    last = _axes(fig, 'Last four periods')
    boxes = [lab.get_window_extent(renderer) for lab in last.get_xticklabels()
             if lab.get_visible() and lab.get_text()
             and last.get_xlim()[0] <= lab.get_position()[0] <= last.get_xlim()[1]]
    assert len(boxes) >= 2
    boxes.sort(key=lambda b: b.x0)
    for a, b in zip(boxes, boxes[1:], strict=False):
        assert a.x1 < b.x0, 'tick labels overlap'
    assert 's [ms]' in last.get_xlabel()          # time from the window start, in ms


def test_titles_and_labels_say_what_is_drawn(monkeypatch, tmp_path):
    rng = np.random.default_rng(3)
    t = np.arange(150) * 6e-6                      # 0.9 ms, quiet: round-off noise only
    v = 3e-20 * rng.standard_normal(t.size)
    fig = _figure(monkeypatch, tmp_path, t, v)
    titles = [ax.get_title() for ax in fig.axes]
    assert not any('last 0 ms' in x for x in titles), titles
    assert not any('growth towards the limit cycle' in x for x in titles), titles
    spectrum = _axes(fig, 'Spectrum of the last')
    assert 'ms' in spectrum.get_title()
    fig = _figure(monkeypatch, tmp_path, *_late_squeal())
    assert any('growth towards the limit cycle' in ax.get_title() for ax in fig.axes)
    spectrum = _axes(fig, 'Spectrum of the last')
    notes = [x.get_text() for x in spectrum.texts if 'dB' in x.get_text()]
    assert notes, 'the peak is labelled'
    assert all('(1e-9 m/s)²/Hz' in x for x in notes), notes   # PSD units on a PSD axis
