"""Linear stability about the slip branch (Section 5.3) and its agreement with simulation."""
import numpy as np
import pytest

from squeal_ros.model.iteration import simulate
from squeal_ros.model.stability import critical_value, mode_stability

from helpers import case_model, fitted_growth_rate

UNSTABLE = {'a': {(2, 1)}, 'b': {(3, 1)}, 'c': {(2, 1), (3, 1)}, 'd': {(2, 1), (3, 1)}}
NOTES_RATES = {'a': {(2, 1): 455}, 'b': {(3, 1): 474}, 'c': {(2, 1): 149, (3, 1): 554},
               'd': {(2, 1): 430, (3, 1): 390}}   # NOTES.md, Table 1 modes


def rates(model):
    return {(s.m, s.n): s.growth_rate_per_s for s in mode_stability(model)}


@pytest.mark.parametrize('case', 'abcd')
@pytest.mark.parametrize('overlay', [(), ('table1_modes.yaml',)], ids=['disc', 'table1'])
def test_table2_unstable_modes_match_section_5_3(case, overlay):
    r = rates(case_model(f'fig7{case}.yaml', *overlay))
    assert {mn for mn, s in r.items() if s > 0} == UNSTABLE[case]
    if case == 'c':
        assert r[(3, 1)] > 2 * r[(2, 1)]                       # (3,1) dominating
    if case == 'd':
        assert r[(2, 1)] == pytest.approx(r[(3, 1)], rel=0.2)  # about equally unstable


@pytest.mark.parametrize('case', 'abcd')
def test_growth_rates_reproduce_notes_with_table1_modes(case):
    r = rates(case_model(f'fig7{case}.yaml', 'table1_modes.yaml'))
    for mn, expected in NOTES_RATES[case].items():
        assert r[mn] == pytest.approx(expected, abs=3)


@pytest.mark.parametrize('case,mode', [('a', (2, 1)), ('b', (3, 1))])
def test_simulated_growth_matches_prediction_within_5_percent(case, mode):
    model = case_model(f'fig7{case}.yaml')
    predicted = rates(model)[mode]
    run = simulate(model, 0.026)           # before |v| reaches velocity_limit (1 m/s)
    assert not run.divergences
    fitted = fitted_growth_rate(run.velocity, model.time_step, 0.008, 0.026)
    assert fitted == pytest.approx(predicted, rel=0.05)


def test_gamma_zero_is_stable_and_gamma_destabilises_every_mode():
    model = case_model('fig7b.yaml', friction__gamma=0.0)
    assert all(s < 0 for s in rates(model).values())
    low = rates(case_model('fig7b.yaml', friction__gamma=5000.0))
    high = rates(case_model('fig7b.yaml', friction__gamma=15000.0))
    assert all(high[mn] > low[mn] for mn in low)


def test_isolated_mode_estimate_within_10_percent():
    """sigma ~ gamma omega |g| / 2 - omega eta (NOTES.md)."""
    model = case_model('fig7b.yaml')
    i = model.modes.labels.index((3, 1))
    omega = 2 * np.pi * model.modes.frequency_hz[i]
    estimate = 15000 * omega * abs(model.modes.g[i]) / 2 - omega * model.modes.loss_factor[i]
    assert rates(model)[(3, 1)] == pytest.approx(estimate, rel=0.10)


def test_critical_gamma_and_loss_factor_are_marginal():
    model = case_model('fig7b.yaml')
    gamma_c = critical_value(model, (3, 1), 'friction.gamma', (1.0, 15000.0))
    assert 0 < gamma_c < 15000
    assert abs(rates(case_model('fig7b.yaml', friction__gamma=gamma_c))[(3, 1)]) < 1e-3
    eta_c = critical_value(model, (3, 1), 'modes.loss_factor', (0.001, 0.1))
    assert 0.004 < eta_c < 0.1                                  # Table 2(b) eta = 0.004 squeals
    assert rates(case_model('fig7b.yaml', modes__loss_factor=[0.07, 0.07, 0.07, eta_c * 1.05,
                                                              0.02]))[(3, 1)] < 0


def test_continuous_and_discrete_agree_for_small_time_step():
    model = case_model('fig7b.yaml', time_step=2e-7)
    d = {(s.m, s.n): s for s in mode_stability(model, method='discrete')}
    c = {(s.m, s.n): s for s in mode_stability(model, method='continuous')}
    for mn in d:
        assert d[mn].frequency_hz == pytest.approx(c[mn].frequency_hz, rel=1e-3)
        assert d[mn].growth_rate_per_s == pytest.approx(c[mn].growth_rate_per_s, abs=20)


def test_measured_table_with_real_g_is_linearised_at_its_steady_velocity():
    """With Re g != 0 a constant force moves the contact: v* = -Re(sum g) F(v*)."""
    from squeal_ros.model.iteration import Simulator
    from squeal_ros.model.stability import effective_slope, operating_point
    model = case_model('fig7b.yaml', 'table1_modes.yaml', friction__law='creep_curve',
                       friction__normal_load=10.0, friction__rolling_speed=0.01,
                       friction__saturation_creepage=1e-3, friction__falling_creepage=5e-3,
                       friction__mu_static=0.3, friction__mu_dynamic=0.2,
                       modes__g_real=[2e-6] * 5, modes__loss_factor=[0.2])
    v_star = operating_point(model)
    v_sim = Simulator(model).advance(int(0.05 / model.time_step)).velocity[-1]
    assert v_star == pytest.approx(v_sim, rel=1e-3)
    assert effective_slope(model) == pytest.approx(model.friction.slope(v_sim, 50e-6), rel=1e-3)
