"""Built-in velocity feedback inside the iteration, tied to the stability analysis."""
import json

import numpy as np
import pytest

from squeal_ros.cli import main
from squeal_ros.model.iteration import Simulator, simulate
from squeal_ros.model.stability import max_growth_rate, mode_stability, stability_map
from squeal_ros.model.system import build_model
from squeal_ros.params import ParameterError

from helpers import fitted_growth_rate

LINEAR = {'friction.law': 'linear', 'velocity_limit': 1e3}
NONCOLLOCATED = {'feedback.enabled': True, 'feedback.gain': 4000.0, 'feedback.delay': 30e-6,
                 'feedback.actuator_angle': 0.2, 'feedback.sensor_radius': 0.03,
                 'feedback.sensor_angle': 0.1}
BANDPASS = {'feedback.enabled': True, 'feedback.gain': 4000.0, 'feedback.delay': 60e-6,
            'feedback.band_center': 6450.0, 'feedback.band_q': 2.0}


def rates(model):
    return {(s.m, s.n): s.growth_rate_per_s for s in mode_stability(model)}


def test_collocated_undelayed_feedback_is_a_lower_slip_slope():
    fb = rates(build_model(dict(LINEAR, **{'feedback.enabled': True, 'feedback.gain': 5000.0})))
    flat = rates(build_model(dict(LINEAR, **{'friction.gamma': 10000.0})))
    for mn in fb:
        assert fb[mn] == pytest.approx(flat[mn], abs=1e-6)


@pytest.mark.parametrize('extra', [NONCOLLOCATED, BANDPASS], ids=['noncollocated', 'bandpass'])
def test_predicted_growth_with_feedback_matches_simulation_within_5_percent(extra):
    model = build_model(dict(LINEAR, **extra))
    predicted = rates(model)[(3, 1)]
    assert predicted == pytest.approx(max_growth_rate(model), rel=1e-9)
    assert abs(predicted - rates(build_model(LINEAR))[(3, 1)]) > 1.0   # feedback acts
    run = simulate(model, 0.03)
    assert not run.divergences
    fitted = fitted_growth_rate(run.velocity, model.time_step, 0.01, 0.03)
    assert fitted == pytest.approx(predicted, rel=0.05)


def test_noncollocated_actuator_drives_the_sin_partners():
    sim = Simulator(build_model(dict(LINEAR, **NONCOLLOCATED)))
    kinds = [k for _, k in sim.state.components]
    assert kinds.count('sin') == 4 and kinds.count('cos') == 5   # m = 1..4 have partners
    sim.advance(5000)
    assert np.any(np.abs(sim.J[5:]) > 0)


def test_feedback_state_persists_across_chunks_and_matches_reference():
    model = build_model(dict(NONCOLLOCATED, **BANDPASS, **{'feedback.actuator_angle': 0.2,
                                                         'observers.radius': [0.03],
                                                         'observers.angle': [1.0]}))
    n = 12000
    one = Simulator(model).advance(n)
    sim = Simulator(model)
    parts = [sim.advance(k) for k in (1, 999, 4000, 7, n - 5007)]
    for f in ('velocity', 'friction_force', 'feedback_force'):
        assert np.array_equal(np.concatenate([getattr(p, f) for p in parts]), getattr(one, f))
    ref = Simulator(model, 'reference').advance(n)
    assert np.max(np.abs(ref.velocity - one.velocity)) <= 1e-9 * np.max(np.abs(one.velocity))
    assert np.max(np.abs(ref.feedback_force - one.feedback_force)) <= \
        1e-9 * np.max(np.abs(one.feedback_force))


def test_enough_collocated_gain_suppresses_fig8b_squeal_by_20_db():
    base = simulate(build_model({}), 0.3).velocity[-8000:]
    critical = 15000 - 3723     # gamma - gamma_c of (3,1) (test_stability)
    quiet = simulate(build_model({'feedback.enabled': True, 'feedback.gain': critical * 1.2}),
                     0.3).velocity[-8000:]
    weak = simulate(build_model({'feedback.enabled': True, 'feedback.gain': critical * 0.8}),
                    0.3).velocity[-8000:]
    assert 20 * np.log10(np.std(base) / np.std(quiet)) >= 20
    assert 20 * np.log10(np.std(base) / np.std(weak)) < 6          # below critical: squeals


def test_force_limit_saturates_the_actuator():
    model = build_model({'feedback.enabled': True, 'feedback.gain': 20000.0,
                         'feedback.force_limit': 0.05})
    w = simulate(model, 0.1).feedback_force
    assert np.max(np.abs(w)) == pytest.approx(0.05)


def test_half_period_delay_destabilises_and_map_shows_it():
    model = build_model(LINEAR)
    growth, labels = stability_map(model, np.array([0.0, 15000.0]), np.array([0.0, 77e-6]))
    assert growth[1, 0] < 0 < growth[0, 0]         # enough gain, no delay: stable
    assert growth[1, 1] > growth[0, 1] > 0         # half a (3,1) period late: worse
    assert labels[1][1] == '(3,1)'


def test_feedback_points_are_validated():
    with pytest.raises(ParameterError, match='feedback.sensor_radius'):
        build_model({'feedback.enabled': True, 'feedback.sensor_radius': 0.05})
    with pytest.raises(ParameterError, match='feedback.actuator_radius'):
        build_model({'modes.source': 'table', 'modes.frequency_hz': [3000.0],
                     'modes.m': [2], 'modes.n': [1], 'modes.loss_factor': [0.01],
                     'modes.g_imag': [1e-6], 'feedback.enabled': True,
                     'feedback.actuator_angle': 1.0})
    with pytest.raises(ParameterError, match='feedback.band_center'):
        build_model({'feedback.enabled': True, 'feedback.band_center': 1e5})


def test_cli_prints_the_gain_delay_map(capsys):
    assert main(['stability', '-p', 'friction.law:=linear', '--map', '--gains', '0:15000:2',
                 '--delays', '0:7.7e-5:2', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    g = np.array(out['max_growth_rate_per_s'])
    assert g.shape == (2, 2) and g[1, 0] < 0 < g[1, 1]
