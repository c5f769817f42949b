"""modes.source 'fe' in the model: time domain against the Bessel disc, refusals, the disk
cache, radiation of FE modes, and ``squeal wheel-modes``."""
import json
import os

import numpy as np
import pytest
import yaml
from scipy.signal import hilbert

from squeal_ros.cli import main
from squeal_ros.model import wheel_modes as wm_mod
from squeal_ros.model.iteration import simulate
from squeal_ros.model.radiation import radiation_efficiency, radiator
from squeal_ros.model.system import build_model
from squeal_ros.params import ParameterError

ANNULUS = {'wheel': {'profile': [[0.1, -0.002], [0.38, -0.002], [0.38, 0.002], [0.1, 0.002]],
                     'support': 'bore',
                     'material': {'youngs_modulus': 2.1e11, 'density': 7850.0,
                                  'poisson_ratio': 0.3},
                     'contact': {'radius': 0.38, 'z': 0.0}}}
THIN_DISC = {'disc.outer_radius': 0.38, 'disc.inner_radius': 0.1, 'disc.thickness': 0.004,
             'disc.youngs_modulus': 2.1e11, 'disc.density': 7850.0}
COMMON = {'friction.law': 'linear', 'friction.gamma': 40.0, 'friction.f0': 1e-3,
          'modes.normalisation': 'point_mobility'}


@pytest.fixture(scope='module')
def wheel_file(tmp_path_factory):
    d = tmp_path_factory.mktemp('fe')
    before = os.environ.get('SQUEAL_CACHE_DIR')
    os.environ['SQUEAL_CACHE_DIR'] = str(d / 'cache')       # a private disk cache
    path = d / 'annulus.yaml'
    path.write_text(yaml.safe_dump(ANNULUS))
    yield str(path)
    if before is None:
        os.environ.pop('SQUEAL_CACHE_DIR', None)
    else:
        os.environ['SQUEAL_CACHE_DIR'] = before


def _fe(path, **extra):
    return build_model({**COMMON, 'modes.source': 'fe', 'wheel.file': path, 'wheel.m_max': 3,
                        'wheel.f_max': 100.0, 'wheel.loss_factor': 0.2,
                        'wheel.loss_axial': [0.2, 0.2, 0.001], **extra})


def _frequency_and_growth(model, duration=0.8):
    blk = simulate(model, duration)
    sel = blk.t > 0.3
    a = hilbert(blk.velocity[sel] - np.mean(blk.velocity[sel]))
    t = blk.t[sel]
    k = slice(len(t) // 10, -len(t) // 10)
    growth = np.polyfit(t[k], np.log(np.abs(a))[k], 1)[0]
    freq = np.polyfit(t[k], np.unwrap(np.angle(a))[k], 1)[0] / (2 * np.pi)
    return freq, growth


def test_time_domain_thin_disc_fe_against_bessel(wheel_file):
    """Mode (2,1) unstable (η = 0.001), the others damped (η = 0.2): growth ~ 9 /s."""
    fe = _fe(wheel_file)
    assert [fe.modes.family[j] for j in range(len(fe.modes))] == ['axial'] * 4
    disc = build_model({**COMMON, **THIN_DISC, 'modes.m': [0, 1, 2, 3], 'modes.n': [1] * 4,
                        'modes.loss_factor': [0.2, 0.2, 0.001, 0.2]})
    f_fe, s_fe = _frequency_and_growth(fe)
    f_b, s_b = _frequency_and_growth(disc)
    assert s_b > 5.0                            # well away from the stability boundary
    assert f_fe == pytest.approx(f_b, rel=0.01)
    assert s_fe == pytest.approx(s_b, rel=0.01)


@pytest.mark.parametrize('extra, name', [
    ({'modes.normalisation': 'paper'}, 'modes.normalisation'),
    ({'modes.m': [1, 2]}, 'modes.m'),
    ({'modes.loss_factor': [0.01, 0.01]}, 'modes.loss_factor'),
    ({'contact.radius': 0.3}, 'contact.radius'),
    ({'wheel.loss_factor': -1.0, 'wheel.loss_axial': []}, 'wheel.loss_factor'),
    ({'wheel.file': ''}, 'wheel.file'),
])
def test_fe_model_refusals_name_the_parameter(wheel_file, extra, name):
    with pytest.raises(ParameterError) as err:
        _fe(wheel_file, **extra)
    assert str(err.value).startswith(name) and '\n' not in str(err.value)


def test_loss_factor_keyed_by_m_and_family(wheel_file):
    model = _fe(wheel_file, **{'wheel.loss_axial': [0.3, 0.02]})
    eta = dict(zip(model.modes.labels, model.modes.loss_factor, strict=True))
    assert eta[(0, 1)] == 0.3 and eta[(1, 1)] == 0.02
    assert eta[(2, 1)] == 0.2 and eta[(3, 1)] == 0.2        # beyond the list: the default


def test_cache_hit_and_corrupt_entry_recomputed(wheel_file):
    from squeal_ros.model.wheel_section import load_section
    sec = load_section(wheel_file)
    wm_mod._MEMO.clear()
    first = wm_mod.wheel_modes(sec, 1, 100.0)
    files = list(wm_mod.cache_dir().glob('wheel_*.npz'))
    assert files
    wm_mod._MEMO.clear()
    again = wm_mod.wheel_modes(sec, 1, 100.0)
    assert [m.frequency_hz for m in again.modes] == [m.frequency_hz for m in first.modes]
    key = wm_mod.cache_key(sec, {'m_max': 1, 'f_max': 100.0, 'tol': 1e-3,
                                 'corner_factor': 0.1, 'grading': 0.3, 'refine': 1.5})
    path = wm_mod.cache_dir() / f'wheel_{key}.npz'
    assert path.exists()
    path.write_bytes(b'not an npz file')
    wm_mod._MEMO.clear()
    fixed = wm_mod.wheel_modes(sec, 1, 100.0)
    assert [m.frequency_hz for m in fixed.modes] == pytest.approx(
        [m.frequency_hz for m in first.modes], rel=1e-12)
    assert wm_mod._load(path).modes == fixed.modes          # rewritten, readable
    other = wm_mod.cache_key(sec, {'m_max': 2, 'f_max': 100.0, 'tol': 1e-3,
                                   'corner_factor': 0.1, 'grading': 0.3, 'refine': 1.5})
    assert other != key


def test_flat_disc_radiation_equals_the_disc_rayleigh_integral(wheel_file):
    """The field-side face of a flat FE disc moves as the Bessel R_mn: same σ at the same k."""
    from squeal_ros.model.radiation import field_face_velocity
    fe = _fe(wheel_file)
    disc = build_model({**COMMON, **THIN_DISC, 'modes.m': [0, 1, 2, 3], 'modes.n': [1] * 4,
                        'modes.loss_factor': [0.2, 0.2, 0.001, 0.2]})
    wheel = fe.modes.wheel
    for j, md in enumerate(disc.modes.disc_modes):
        k = 2 * np.pi * 3000.0 / 343.23
        index = [i for i, w in enumerate(wheel.modes) if (w.m, w.rank) == fe.modes.labels[j]][0]
        radial, lo, hi = field_face_velocity(wheel, index, -1.0)
        s_fe = radiation_efficiency(radial, md.m, lo, hi, k)
        s_disc = radiation_efficiency(md.radial, md.m, 0.1, 0.38, k)
        assert s_fe == pytest.approx(s_disc, rel=0.01), md.m
    rad, rad_disc = radiator(fe), radiator(disc)
    assert all(r.modelled and r.sigma > 0 for r in rad.modes)
    for r, rd in zip(rad.modes, rad_disc.modes, strict=False):   # <v²>/q² of the face: same shape
        assert r.beta == pytest.approx(rd.beta, rel=0.01), r.m


def test_unmodelled_sound_is_marked_not_zero(wheel_file):
    model = build_model({**COMMON, 'modes.source': 'fe',
                         'wheel.file': 'config/wheels/paper_disc.yaml', 'wheel.m_max': 0,
                         'wheel.f_max': 12000.0, 'wheel.loss_factor': 0.01})
    rad = radiator(model)
    tors = [j for j in range(len(model.modes)) if model.modes.family[j] == 'torsional']
    assert tors
    assert all(not rad.modes[j].modelled and np.isnan(rad.modes[j].sigma) for j in tors)
    assert rad.not_modelled == [model.modes.labels[j] for j in tors]


def test_wheel_modes_cli_json_and_plot(wheel_file, tmp_path, capsys):
    png = tmp_path / 'modes.png'
    assert main(['wheel-modes', wheel_file, '--m-max', '2', '--f-max', '100', '--json',
                 '--plot', str(png)]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r['m'] for r in sorted(rows, key=lambda r: r['m'])] == [0, 1, 2]
    for r in rows:
        assert {'m', 'family', 'order', 'frequency_hz', 'nodal_circles', 'energy_fractions',
                'modal_mass_kg'} <= set(r)
        assert r['family'] == 'axial' and r['nodal_circles'] == 0
        assert sum(r['energy_fractions'].values()) == pytest.approx(1.0)
    assert png.stat().st_size > 10000
    assert main(['wheel-modes', 'no/such/wheel.yaml']) == 2


def test_wheel_modes_plot_says_when_it_draws_only_the_lowest_modes(wheel_file, tmp_path,
                                                                   capsys, monkeypatch):
    import squeal_ros.io.wheel_plot as wheel_plot
    monkeypatch.setattr(wheel_plot, 'MAX_PLOT_MODES', 2)
    png = tmp_path / 'modes.png'
    assert main(['wheel-modes', wheel_file, '--m-max', '2', '--f-max', '100',
                 '--plot', str(png)]) == 0
    err = capsys.readouterr().err
    assert err == f'squeal: note: {png} draws the lowest 2 of the 3 modes (one figure holds ' \
        'no more)\n'


def test_stability_and_critical_values_on_fe(wheel_file):
    """(2,1) grows; its critical η (neutral growth) is that of the Bessel disc within 1 %."""
    from squeal_ros.model.margins import margins
    from squeal_ros.model.stability import critical_value, mode_stability
    model = _fe(wheel_file)
    rows = {(s.m, s.n): s for s in mode_stability(model)}
    assert rows[(2, 1)].unstable and not rows[(1, 1)].unstable
    eta_c = critical_value(model, (2, 1), 'modes.loss_factor', (0.001, 0.5))
    disc = build_model({**COMMON, **THIN_DISC, 'modes.m': [0, 1, 2, 3], 'modes.n': [1] * 4,
                        'modes.loss_factor': [0.2, 0.2, 0.001, 0.2]})
    eta_b = critical_value(disc, (2, 1), 'modes.loss_factor', (0.001, 0.5))
    assert eta_c == pytest.approx(eta_b, rel=0.01)
    lead = [r for r in margins(model) if r.stability.unstable]
    assert [(r.stability.m, r.stability.n) for r in lead] == [(2, 1)]


def test_sweep_per_mode_axis_on_fe(wheel_file):
    from squeal_ros.studies.spec import Axis, apply_case
    base = {**COMMON, 'modes.source': 'fe', 'wheel.file': wheel_file, 'wheel.m_max': 3,
            'wheel.f_max': 100.0, 'wheel.loss_factor': 0.2, 'wheel.loss_axial': [0.2, 0.2, 0.001]}
    from squeal_ros.params import defaults
    full = {**defaults('model'), **base}
    axis = [Axis('modes.loss_factor(3,1)', 'modes.loss_factor', (3, 1), (0.05,))]
    p = apply_case(full, axis, {'modes.loss_factor(3,1)': 0.05})
    assert p['modes.loss_factor'] == [0.2, 0.2, 0.001, 0.05]
    assert build_model(p).modes.loss_factor.tolist() == [0.2, 0.2, 0.001, 0.05]


def test_squeal_modes_json_on_fe_gives_family_and_not_modelled(wheel_file, capsys):
    args = ['modes', '--json', '-p', 'modes.source:=fe', '-p',
            'wheel.file:=config/wheels/paper_disc.yaml', '-p', 'wheel.m_max:=0', '-p',
            'wheel.f_max:=12000', '-p', 'modes.normalisation:=point_mobility', '-p',
            'wheel.loss_factor:=0.01']
    assert main(args) == 0
    rows = json.loads(capsys.readouterr().out)['modes']
    fam = {r['family']: r for r in rows}
    assert set(fam) == {'axial', 'torsional'}
    assert fam['axial']['radiation_efficiency'] > 0
    assert fam['torsional']['radiation_efficiency'] is None          # not modelled
    assert main(args[:-2] + ['-p', 'modes.normalisation:=paper']) == 2
