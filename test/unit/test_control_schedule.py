"""The wheel's control schedule without ROS: held value, runs, timed blocks, watchdog."""
import math

import numpy as np
import pytest

from squeal_ros.live.control_schedule import HORIZON_BLOCKS, ControlSchedule

DT = 1e-5


@pytest.fixture
def sched():
    reports = []
    s = ControlSchedule(DT, lambda kind, detail: reports.append((kind, detail)))
    s.reports = reports
    return s


def test_held_value_applies_outside_runs_and_a_run_starts_at_the_next_sample(sched):
    sched.hold(0.5, now=0.0)
    assert sched.take(0, 4) == 0.5 and sched.committed == 4 and not sched.held_fresh
    assert sched.add(None, np.array([1.0, 2.0, 3.0]), block=4, now=0.1)
    u = sched.take(4, 4)
    np.testing.assert_array_equal(u, [1.0, 2.0, 3.0, 0.5])
    assert sched.take(8, 4) == 0.5 and not sched.scheduled


def test_timed_block_is_a_zero_order_hold_between_its_times(sched):
    t = np.array([2, 5, 6]) * DT
    assert sched.add(t, np.array([1.0, -1.0, 4.0]), block=10, now=0.0)
    assert sched.covered(2) and sched.covered(6) and not sched.covered(7)
    u = sched.take(0, 10)
    np.testing.assert_array_equal(u, [0, 0, 1, 1, 1, -1, 4, 0, 0, 0])


def test_samples_already_simulated_are_dropped_and_counted(sched):
    sched.take(0, 10)                                   # samples 0..9 simulated
    t = np.arange(6, 14) * DT
    assert sched.add(t, np.arange(6, 14, dtype=float), block=10, now=0.0)
    assert sched.late_samples == 4
    np.testing.assert_array_equal(sched.take(10, 4), [10, 11, 12, 13])
    assert sched.add(np.array([1, 2]) * DT, np.ones(2), block=10, now=0.0)   # all late
    assert sched.late_samples == 6
    assert [k for k, _ in sched.reports] == ['control_force_block.late'] * 2


def test_runs_beyond_the_horizon_are_refused_and_change_nothing(sched):
    block = 4
    too_long = np.zeros(HORIZON_BLOCKS * block + 1)
    assert not sched.add(None, too_long, block=block, now=0.0)
    far = np.array([0, HORIZON_BLOCKS * block + 1]) * DT
    assert not sched.add(far, np.ones(2), block=block, now=0.0)
    assert not sched.scheduled and sched.last_control is None
    assert [k for k, _ in sched.reports] == ['control_force_block.out_of_horizon'] * 2


def test_queued_input_beyond_two_horizons_drops_the_oldest_run(sched):
    block = 2
    n = HORIZON_BLOCKS * block
    for value in (1.0, 2.0, 3.0):
        sched.add(None, np.full(n, value), block=block, now=0.0)
    assert [k for k, _ in sched.reports] == ['control_force_block.flood']
    # the oldest run is gone; the two later ones overlap from sample 0, the later wins
    np.testing.assert_array_equal(sched.take(0, 2), [3.0, 3.0])


def test_watchdog_returns_the_force_to_zero_and_drops_runs(sched):
    assert sched.check_watchdog(0.0, watchdog=0.5) == math.inf     # no message yet
    sched.hold(2.0, now=1.0)
    sched.add(None, np.ones(3), block=4, now=1.0)
    assert sched.check_watchdog(1.2, watchdog=0.5) == pytest.approx(1.5)
    assert sched.check_watchdog(1.6, watchdog=0.5) == math.inf
    assert sched.held == 0.0 and not sched.scheduled and sched.state().startswith('watchdog')
    assert sched.take(0, 3) == 0.0
    sched.hold(1.0, now=2.0)                       # a new message re-arms it
    assert not sched.watchdog_tripped and sched.state() == 'held'
    assert sched.check_watchdog(2.1, watchdog=0.0) == math.inf     # 0: off
