"""Parameter guidance from the stability analysis: the critical γ and η of unstable
modes, the critical slope of any law, and which slope would make a quiet law squeal."""
import json

import pytest

from squeal_ros.cli import main as cli_main
from squeal_ros.params import resolve

from helpers import config


# --------------------------------------------------------------- 6. parameter guidance
def test_stability_prints_critical_gamma_and_eta_of_unstable_modes(capsys):
    from squeal_ros.model import build_model, mode_stability
    assert cli_main(['stability', '--params-file', config('fig8b.yaml'), '--json']) == 0
    rows = {(r['m'], r['n']): r for r in json.loads(capsys.readouterr().out)['modes']}
    r31 = rows[(3, 1)]
    assert r31['critical_gamma_n_s_per_m'] == pytest.approx(3723, abs=1)   # README, Sec. 5.3
    eta_c = r31['critical_loss_factor']
    assert rows[(2, 1)]['critical_gamma_n_s_per_m'] is None              # stable mode
    # physics: just below eta_c (3,1) grows, just above it decays
    for factor, sign in ((0.99, 1), (1.01, -1)):
        eta = [0.07, 0.07, 0.07, eta_c * factor, 0.02]
        m = build_model(resolve([config('fig8b.yaml')], [f'modes.loss_factor:={eta}']))
        assert sign * mode_stability(m)[3].growth_rate_per_s > 0
    assert cli_main(['stability', '--params-file', config('fig8b.yaml')]) == 0
    out = capsys.readouterr().out
    assert 'gamma_c [N s/m]' in out and 'eta_c' in out
    line = next(ln for ln in out.splitlines() if 'UNSTABLE' in ln)
    assert '3722.8' in line and f'{eta_c:.4g}' in line


def test_critical_slope_is_gamma_c_for_the_slip_branch_and_holds_for_any_law():
    from squeal_ros.model import build_model
    from squeal_ros.model.stability import critical_slope, critical_value
    model = build_model(resolve([config('fig8b.yaml')]))
    gamma_c = critical_value(model, (3, 1), 'friction.gamma', (0.0, 15000.0))
    assert critical_slope(model, (3, 1)) == pytest.approx(gamma_c, rel=1e-7)
    creep = build_model(resolve([config('fig8b.yaml')], LARGE_V_CREEP))
    assert critical_slope(creep, (3, 1)) == pytest.approx(gamma_c, rel=1e-7)


def test_critical_slope_finds_a_mode_that_grows_only_in_a_band_of_slopes():
    """fig8c's (2,1) grows from gamma_c = 11 237 N s/m, and is stable again well before
    1e5: a scan by decades (1, 10, ... 1e5) stepped over the band and said 'stable'."""
    from squeal_ros.model import build_model
    from squeal_ros.model.stability import critical_slope, critical_value, mode_stability
    model = build_model(resolve([config('fig8c.yaml')]))
    gamma_c = critical_value(model, (2, 1), 'friction.gamma', (0.0, 15000.0))
    assert critical_slope(model, (2, 1)) == pytest.approx(gamma_c, rel=1e-7)
    i = model.modes.labels.index((2, 1))
    assert mode_stability(model, slope=1e5)[i].growth_rate_per_s < 0   # the band is closed
    assert mode_stability(model, slope=2e4)[i].growth_rate_per_s > 0


#: the creep curve at V = 0.1 m/s, U = 5 m/s (creepage 0.02) with its fall placed at the
#: operating point: a check of the criterion, not measured wheel/rail data
LARGE_V_CREEP = ['friction.law:=creep_curve', 'crabbing_speed:=0.1', 'friction.rolling_speed:=5.0',
                 'friction.saturation_creepage:=0.01', 'friction.falling_creepage:=0.01']


def test_a_bounded_law_at_large_v_is_quiet_and_says_which_slope_would_squeal(capsys):
    # the shipped coefficients put V = 0.1 m/s on the creep curve's flat part: quiet, and
    # the start line says what slope the first mode needs
    from squeal_ros.model import build_model
    from squeal_ros.model.margins import describe
    from squeal_ros.model.stability import effective_slope
    for law in ('coulomb', 'bowed_string', 'creep_curve'):
        model = build_model(resolve([config('wheel.yaml')],
                                    [f'friction.law:={law}', 'crabbing_speed:=0.1']))
        text = describe(model)
        assert abs(effective_slope(model)) < 1.0, text
        assert 'no unstable mode: mode (3,1) grows only for dF/dv > 3722.8 N s/m' in text
    # the guidance holds: with the fall at the operating point, a normal load that gives
    # twice the critical slope squeals at the predicted mode, 0.7 times is quiet
    base = build_model(resolve([config('fig8b.yaml')], LARGE_V_CREEP))
    per_newton = effective_slope(base) / base.params['friction.normal_load']
    for factor, squeals in ((2.0, True), (0.7, False)):
        load = factor * 3722.79 / per_newton
        code = cli_main(['simulate', '--params-file', config('fig8b.yaml'),
                         *[a for rule in LARGE_V_CREEP + [f'friction.normal_load:={load}']
                           for a in ('-p', rule)], '--duration', '1', '--json'])
        summary = json.loads(capsys.readouterr().out)
        assert code == 0 and summary['squeal'] is squeals, summary
        if squeals:
            from squeal_ros.model.margins import leading
            lead = leading(build_model(resolve([config('fig8b.yaml')], LARGE_V_CREEP
                                               + [f'friction.normal_load:={load}'])))
            assert summary['mode'] == [3, 1] and summary['divergences'] == 0
            assert summary['frequency_hz'] == pytest.approx(lead.frequency_hz, rel=5e-3)
            assert summary['growth_rate_per_s'] == pytest.approx(lead.growth_rate_per_s,
                                                                 rel=0.05)
            # the limit cycle is of the order of V (Section 6)
            assert 0.02 < summary['final_amplitude'] < 0.2
