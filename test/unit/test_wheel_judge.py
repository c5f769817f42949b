"""The spectrum node's judge (squeal_ros/live/wheel_judge.py): the wheel's model from its
parameters, its modes' growth rates as the offline verdict takes them, one decay criterion
(tone_decays), the fixed 1 dB where no model can be built."""
import os

import numpy as np
import pytest

from squeal_ros import analysis as A
from squeal_ros.live.spectrum_stream import node_specs
from squeal_ros.live.wheel_judge import change_lines, judge_from, judged_names, wheel_model
from squeal_ros.model.system import build_model
from squeal_ros.params.paramfile import resolve
from squeal_ros.params.vehicle import vehicle_file_params
from squeal_ros.runs.pipeline import mode_growth_rates

from conftest import ROOT

FIG8B = os.path.join(ROOT, 'config', 'fig8b.yaml')
TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_example.yaml')
SLOW = 'modes.loss_factor:=[0.07, 0.07, 0.07, 0.01595, 0.02]'


def test_the_growth_rates_are_those_of_the_offline_verdict():
    values = resolve([FIG8B], ['friction.gamma:=2000.0'])
    judge = judge_from(values)
    assert judge.rates == pytest.approx(mode_growth_rates(build_model(values)), rel=1e-12)
    assert judge.growth((3, 1)) == pytest.approx(-75.2, abs=0.5)      # squeal stability
    assert judge.growth((9, 9)) is None and judge.growth(None) is None


def test_a_slow_ring_down_decays_by_its_mode_s_rate_not_by_1_db():
    judge = judge_from(resolve([FIG8B], [SLOW]))
    rate = judge.growth((3, 1))
    assert -3.0 < rate < 0
    ring = A.ring_down_db(rate, 0.1)                          # about -0.6 dB
    assert -A.MAX_DECAY_DB < ring < 0
    assert judge.decays(ring, (3, 1), 0.1)                    # its own ring-down
    assert not judge.decays(0.2 * ring, (3, 1), 0.1)         # holds its level
    assert not A.decaying(ring)                               # the 1 dB rule alone: no
    # a tone no mode names: the 1 dB rule
    assert not judge.decays(ring, None, 0.1) and judge.decays(-1.5, None, 0.1)


def test_a_growing_mode_does_not_ring_down():
    judge = judge_from(resolve([FIG8B], []))
    assert judge.growth((3, 1)) > 0
    assert not judge.decays(-5.0, (3, 1), 0.1)                # its limit cycle following V
    assert judge.decays(-5.0, (1, 1), 0.1)                    # a stable mode: it decays


def test_a_refused_parameter_set_keeps_the_1_db_rule_and_says_why():
    values = {**resolve([FIG8B], []), 'time_step': 1e-3}     # too large for 6.5 kHz
    judge = judge_from(values)
    assert judge.rates is None and judge.model is None
    assert 'time_step' in judge.note and '1 dB' in judge.rule
    assert judge.modes.labels == build_model(resolve([FIG8B], [])).modes.labels
    assert judge.decays(-1.5, (3, 1), 0.1) and not judge.decays(-0.6, (3, 1), 0.1)


def test_a_new_crabbing_speed_repeats_only_the_stability_analysis():
    """The tram's Polach law: its slope, and so the growth rates, depend on V."""
    values = {s.name: s.default for s in node_specs()}
    values.update({'vehicle.file': TRAM, 'crabbing_speed': 0.29})
    first = judge_from(values)
    V = 0.1
    second = judge_from({**values, 'crabbing_speed': V}, first)
    assert second.modes is first.modes and second.model.crabbing_speed == V
    ref = mode_growth_rates(wheel_model({**values, 'crabbing_speed': V}))   # a rebuild
    assert second.rates == pytest.approx(ref, rel=1e-9)
    assert second.rates != pytest.approx(first.rates)
    assert change_lines(first, second, 'node /wheel') == []      # nothing to log
    other = judge_from({**values, 'friction.gamma': 2000.0}, first)
    assert other.modes is not first.modes                         # a rebuild
    lines = change_lines(None, first, 'own parameters')
    assert lines[0].startswith('modal set from own parameters: (0,1)') and 'ring-down' in lines[1]
    assert '0.29 m/s' in lines[1]
    refused = judge_from({**values, 'time_step': 1e-3}, first)
    assert change_lines(first, refused, 'own parameters') == [refused.rule]


def test_a_vehicle_file_gives_the_fe_wheel_s_model():
    assert 'wheel.file' in judged_names() and 'vehicle.file' in judged_names()
    values = {s.name: s.default for s in node_specs()}
    values['vehicle.file'] = TRAM
    model = wheel_model(values)
    ref = build_model(vehicle_file_params(TRAM))
    assert model.modes.family is not None
    assert model.modes.labels == ref.modes.labels
    assert np.array_equal(model.modes.frequency_hz, ref.modes.frequency_hz)
    bad = judge_from({**values, 'vehicle.file': os.path.join(ROOT, 'nowhere.yaml')})
    assert bad.rates is None and 'vehicle.file' in bad.note


def test_the_spectrum_window_judges_through_the_judge():
    """velocity_window hands the judge's verdict to the detector: a loud, tonal window
    whose level falls by its stable mode's ring-down does not switch squeal on."""
    from squeal_ros.live.spectrum_report import velocity_window
    from squeal_ros.live.spectrum_stream import Settings
    values = {s.name: s.default for s in node_specs()}
    judge = judge_from({**resolve([FIG8B], [SLOW])})
    rate = judge.growth((3, 1))
    dt, f0 = 6e-6, float(judge.modes.frequency_hz[3])
    t = np.arange(int(round(0.1 / dt))) * dt
    x = 1e-4 * np.exp(rate * t) * np.sin(2 * np.pi * f0 * t)
    frame = A.analyze_frame(x, 1 / dt)
    assert frame.level_db > 40 and frame.prominence_db > 10
    assert -A.MAX_DECAY_DB < frame.level_change_db < 0
    s = Settings.from_values(values)
    on = velocity_window(frame, 0.1, s, judge.modes, A.SquealDetector(on_hold_s=0.0), 2e4)
    assert on.squealing and on.mode == (3, 1)                 # the 1 dB rule alone
    off = velocity_window(frame, 0.1, s, judge.modes, A.SquealDetector(on_hold_s=0.0), 2e4,
                          judge)
    assert not off.squealing and off.mode == (3, 1)
