"""The spectrum node judges a wheel's stream on the wheel's own model, fetched from the
wheel (``wheel_node``): a stable mode's ring-down is no squeal even where it falls by less
than the fixed 1 dB (the verdict of test/unit/test_ring_down_verdict.py), a limit cycle is,
an FE wheel's modes (a vehicle file) name the tone, and a new V on the wheel's topic
refreshes the growth rates."""
import os

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from squeal_ros import analysis as A
from squeal_ros.live.wheel_judge import growth_rates, wheel_model
from squeal_ros.model.stability import mode_stability
from squeal_ros.nodes.spectrum import SpectrumNode

from conftest import ROOT
from helpers import Spinner

FIG8B = os.path.join(ROOT, 'config', 'fig8b.yaml')
TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_example.yaml')
#: mode (3,1) just above its critical loss factor (0.01592 for fig8b): δ about -1.4 1/s
SLOW = {'modes.loss_factor': [0.07, 0.07, 0.07, 0.01595, 0.02]}
#: gamma 2000 N s/m: every mode stable, (3,1) at -75 1/s
FAST = {'friction.gamma': 2000.0}


@pytest.fixture
def beside(ros_context, harness):
    """``beside(duration, cli_args, **params)``: a wheel with these parameters (not yet
    streaming) and a spectrum node reading its model (``wheel_node``); returns the spectrum
    node once its judge is the wheel's, then streams ``duration`` s and waits for the
    analyses of it."""
    made = []

    def make(duration, cli_args=None, **params):
        wheel, probe = harness(autostart=False, cli_args=cli_args,
                               **{k.replace('.', '__'): v for k, v in params.items()})
        node = SpectrumNode(context=ros_context, parameter_overrides=[
            Parameter('wheel_node', value='wheel'), Parameter('max_analysis_rate', value=0.0)])
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(node)
        made.append((node, Spinner(ex)))
        probe.wait(lambda: node.modes_source == 'node /wheel', 30, "the wheel's model")
        probe.wait_matched()
        assert node.judge.model is not None
        assert node.judge.modes.labels == wheel.model.modes.labels
        wheel.start()
        probe.wait(lambda: node.frames() and node.frames()[-1].t_end >= duration, 120,
                   f'{duration} s analysed')
        wheel.stop()
        make.probe = probe
        return wheel, node
    yield make
    for node, spinner in made:
        spinner.close()
        node.destroy_node()


def _old_rule(frames):
    """What the fixed 1 dB rule alone (the detector with the node's defaults) says."""
    det = A.SquealDetector(on_hold_s=0.0, off_hold_s=0.1)
    return [det.update(f.t_end, f.prominence_db, f.level_db, f.level_change_db)
            for f in frames]


def test_a_slow_ring_down_just_above_the_critical_loss_factor_is_no_squeal(beside):
    wheel, node = beside(0.5, ['--ros-args', '--params-file', FIG8B], **SLOW)
    rate = node.judge.growth((3, 1))
    assert rate == pytest.approx(mode_stability(wheel.model)[3].growth_rate_per_s)
    assert -3.0 < rate < 0
    frames = node.frames()
    assert not any(f.squealing for f in frames) and not node.squealing
    # loud, tonal (3,1) windows falling by less than 1 dB: the 1 dB rule said squeal
    slow = [f for f in frames if f.mode == (3, 1) and f.level_db > 40
            and f.prominence_db > 10 and -A.MAX_DECAY_DB < f.level_change_db < 0]
    assert slow, frames
    assert any(_old_rule(frames))
    for f in slow:       # each falls by about its own ring-down 4.34 δ T (T = 0.1 s)
        assert f.level_change_db <= 0.5 * A.ring_down_db(rate, 0.1)


def test_a_fast_ring_down_at_gamma_2000_is_no_squeal(beside):
    wheel, node = beside(0.3, ['--ros-args', '--params-file', FIG8B], **FAST)
    assert max(node.judge.rates) < 0 and node.judge.growth((3, 1)) == pytest.approx(-75, abs=2)
    frames = node.frames()
    assert any(f.level_db > 40 and f.prominence_db > 10 for f in frames), frames
    assert not any(f.squealing for f in frames) and not node.squealing
    diag = {kv.key: kv.value for kv in node.diagnostics_status().values}
    assert diag['modal set'] == 'node /wheel'
    assert diag['decay judged by'].startswith("decay: each mode's ring-down")


def test_fig8b_at_its_squealing_point_still_squeals(beside):
    wheel, node = beside(0.3, ['--ros-args', '--params-file', FIG8B])
    assert node.judge.growth((3, 1)) > 0
    last = node.frames()[-1]
    assert node.squealing and last.squealing and last.mode == (3, 1)


def test_an_fe_wheel_of_a_vehicle_file_names_its_1_1_mode(beside):
    """The tram example in the curve of ``squeal assess`` (R = 25 m, 15 km/h): squeal in
    the FE wheel's (1,1) mode at about 147 Hz (test/ros/test_demo_status.py)."""
    wheel, node = beside(0.3, None, **{'vehicle.file': TRAM, 'operation.mode': 'curve',
                                       'operation.curve_radius': 25.0,
                                       'operation.speed': 15 / 3.6})
    assert wheel.model.modes.family is not None                 # the FE wheel's modes
    assert list(node.modes.frequency_hz) == list(wheel.model.modes.frequency_hz)
    assert node.judge.growth((1, 1)) > 0
    last = node.frames()[-1]
    assert last.mode == (1, 1) and node.squealing
    j = node.modes.labels.index((1, 1))
    assert last.frequency_hz == pytest.approx(node.modes.frequency_hz[j], rel=0.02)


def test_a_new_crabbing_speed_on_the_wheel_s_topic_refreshes_the_growth_rates(beside):
    """The tram's Polach law: the growth rates depend on V.  A V on the wheel's topic
    reaches its crabbing_speed parameter, whose event makes the spectrum node re-read
    the wheel and repeat the stability analysis on the same model."""
    wheel, node = beside(0.1, None, **{'vehicle.file': TRAM, 'crabbing_speed': 0.29})
    before = node.judge
    assert before.model.crabbing_speed == pytest.approx(0.29)
    wheel.start()
    beside.probe.pub_V.publish(Float64(data=0.1))
    beside.probe.wait(lambda: node.judge.model.crabbing_speed == pytest.approx(0.1), 30,
                      'the growth rates at the new V')
    wheel.stop()
    after = node.judge
    assert after.modes is before.modes                   # the model kept, V replaced
    ref = growth_rates(wheel_model({'vehicle.file': TRAM, 'crabbing_speed': 0.1}))
    assert after.rates == pytest.approx(ref, rel=1e-9)
    assert after.growth((1, 1)) != pytest.approx(before.growth((1, 1)), rel=1e-3)
