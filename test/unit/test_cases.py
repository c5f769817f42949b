"""The paper's cases (Figures 7-8, Table 2) from the shipped params files."""
import numpy as np
import pytest

from squeal_ros.model.iteration import simulate
from squeal_ros.model.system import build_model
from squeal_ros.params.paramfile import resolve

from helpers import band_amplitude, case_model, config, dominant_frequency

DOMINANT = {'a': (2, 1), 'b': (3, 1), 'c': (3, 1), 'd': (2, 1)}
V = 50e-6


def limit_cycle(model, duration=0.3, tail=0.05):
    run = simulate(model, duration)
    n = int(tail / model.time_step)
    return run, run.velocity[-n:]


@pytest.mark.parametrize('overlay', [(), ('table1_modes.yaml',)], ids=['disc', 'table1'])
@pytest.mark.parametrize('case', 'abcd')
def test_fig8_limit_cycle_frequency_and_amplitude(case, overlay):
    model = case_model(f'fig8{case}.yaml', *overlay)
    run, tail = limit_cycle(model)
    f_mode = model.modes.frequency_hz[model.modes.labels.index(DOMINANT[case])]
    assert dominant_frequency(tail, model.time_step) == pytest.approx(f_mode, rel=0.01)
    assert np.max(tail) == pytest.approx(V, rel=0.25)
    assert not run.divergences


@pytest.mark.parametrize('case', 'abcd')
def test_fig7_linear_law_grows_without_bound_in_the_right_modes(case):
    model = case_model(f'fig7{case}.yaml', velocity_limit=1e3)
    run = simulate(model, 0.04)
    dt = model.time_step
    n = int(0.01 / dt)
    early, late = run.velocity[n:2 * n], run.velocity[-n:]
    assert np.max(np.abs(late)) > 1e3 * np.max(np.abs(early))       # unbounded growth
    freq = dict(zip(model.modes.labels, model.modes.frequency_hz, strict=True))
    amp = {mn: band_amplitude(late, dt, freq[mn]) for mn in [(2, 1), (3, 1)]}
    if case in 'ab':
        mode = DOMINANT[case]
        other = (3, 1) if mode == (2, 1) else (2, 1)
        assert amp[mode] > 100 * amp[other]
    elif case == 'c':
        assert amp[(3, 1)] > 10 * amp[(2, 1)] and amp[(2, 1)] > 0
    else:   # (d): both grow, at similar rates; the amplitudes stay comparable
        early_amp = {mn: band_amplitude(early, dt, freq[mn]) for mn in amp}
        for mn in amp:
            assert amp[mn] > 100 * early_amp[mn]


def test_each_case_file_alone_reproduces_its_figure():
    for case in 'abcd':
        values = resolve([config(f'fig8{case}.yaml')])
        assert values['friction.law'] == 'stick_slip'
        assert resolve([config(f'fig7{case}.yaml')])['friction.law'] == 'linear'
    assert resolve([config('wheel.yaml')]) == resolve([config('fig8b.yaml')])


def test_gamma_zero_gives_no_squeal():
    run, tail = limit_cycle(case_model('fig8b.yaml', friction__gamma=0.0), 0.2)
    assert np.max(np.abs(tail)) < 0.01 * V


def test_halving_crabbing_speed_lowers_the_amplitude():
    _, full = limit_cycle(case_model('fig8b.yaml'))
    _, half = limit_cycle(case_model('fig8b.yaml', crabbing_speed=25e-6))
    # the limit cycle follows V (Section 5.3); the F0 part of Delta V makes it fall faster
    assert 0.2 * np.ptp(full) < np.ptp(half) < 0.6 * np.ptp(full)


def test_raising_the_squealing_modes_loss_factor_removes_the_squeal():
    run, tail = limit_cycle(case_model('fig8b.yaml',
                                       modes__loss_factor=[0.07, 0.07, 0.07, 0.02, 0.02]), 0.2)
    assert np.max(np.abs(tail)) < 0.01 * V


@pytest.mark.parametrize('contact', [0.0, 0.03], ids=['rim', 'inside'])
def test_physical_normalisation_needs_scaled_friction_for_same_behaviour(contact):
    """Only gamma g matters (NOTES.md): point mobility with gamma * a^2 gives the same run,
    wherever the contact is ('paper' is the constant factor a^2)."""
    a2 = 0.038 ** 2
    paper = case_model('fig8b.yaml', contact__radius=contact)
    point = case_model('fig8b.yaml', modes__normalisation='point_mobility',
                       friction__gamma=15000 * a2, friction__stick_slope=-1e5 * a2,
                       friction__f0=1.06929 * a2, contact__radius=contact)
    v1 = simulate(paper, 0.05).velocity
    v2 = simulate(point, 0.05).velocity
    assert np.allclose(v1, v2, rtol=1e-6, atol=1e-9 * V)


def test_other_laws_squeal_with_falling_friction():
    model = build_model({'friction.law': 'bowed_string', 'friction.normal_load': 2.0,
                         'friction.mu_static': 0.8, 'friction.mu_dynamic': 0.3,
                         'friction.reference_speed': 1e-4})
    run, tail = limit_cycle(model, 0.3)
    f31 = model.modes.frequency_hz[3]
    assert dominant_frequency(tail, model.time_step) == pytest.approx(f31, rel=0.02)
    assert np.all(np.isfinite(tail)) and np.ptp(tail) > 0.5 * V


def test_noise_excitation_sets_a_floor_that_follows_its_psd_not_the_time_step():
    """A lubricated (stable) wheel under a white contact force rings at its modes: the level
    follows the force PSD (+10 dB per factor 10) and not Delta t, with (3,1) on top."""
    from squeal_ros.analysis import analyze_frame
    levels = {}
    for psd, dt in ((1e-9, 6e-6), (1e-8, 6e-6), (1e-8, 3e-6)):
        model = case_model('fig8b.yaml', friction__gamma=2000.0, excitation__noise_psd=psd,
                           time_step=dt)
        v = simulate(model, 1.0).velocity[-int(0.5 / dt):]
        frame = analyze_frame(v, model.sample_rate)
        assert frame.frequency_hz == pytest.approx(model.modes.frequency_hz[3], rel=0.01)
        levels[psd, dt] = frame.level_db
    assert levels[1e-8, 6e-6] - levels[1e-9, 6e-6] == pytest.approx(10.0, abs=1.5)
    assert levels[1e-8, 3e-6] == pytest.approx(levels[1e-8, 6e-6], abs=1.5)
    assert levels[1e-9, 6e-6] < 60          # far below the 91 dB squeal
