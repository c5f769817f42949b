"""The wheel's live core without ROS: pacing, lockstep, inputs and counters
(squeal_ros/live/wheel_core.py), driven directly as the node's pacing thread does."""
import time

import numpy as np
import pytest

from squeal_ros.live.wheel_config import configure_model, node_specs, wheel_values
from squeal_ros.live.wheel_core import FLOOD_PER_BLOCK, KINDS, WheelCore, warm_up
from squeal_ros.params.paramfile import resolve

from helpers import config


def make_core(**cfg):
    values = {s.name: s.default for s in node_specs()}
    values.update(resolve([config('wheel.yaml')]))
    values.update(cfg)
    values = {k: v for k, v in values.items() if k in {s.name for s in node_specs()}}
    logs = []
    model = configure_model(values)
    warm_up(model)
    core = WheelCore(model, values, wheel_values(values),
                     log=lambda kind, detail, level, so_far: logs.append((kind, so_far)))
    return core, logs


def run_blocks(core, n, timeout=10.0):
    """Plan and advance ``n`` blocks as the pacing thread does; returns the jobs."""
    jobs, end = [], time.monotonic() + timeout
    while len(jobs) < n and time.monotonic() < end:
        job = core.plan()
        if job is None:
            continue
        blk = core.advance(job)
        core.finish(blk, 0.0)
        core.done()
        jobs.append((job, blk))
    return jobs


def test_real_time_pacing_follows_the_steady_clock():
    core, logs = make_core(real_time_factor=1.0, block_duration=0.01)
    core.activate()
    run_blocks(core, 1)
    t0, s0 = time.monotonic(), core.sim.sample
    jobs = run_blocks(core, 20)
    wall = time.monotonic() - t0
    assert len(jobs) == 20
    sim = (core.sim.sample - s0) * core.dt
    assert sim == pytest.approx(20 * core.B * core.dt)
    # 0.2 s of stream at real time: never ahead of the clock, never far behind
    overruns = core.counts['overrun']
    assert time.monotonic() >= core.anchor_wall + (core.sim.sample - core.anchor_sample) * core.dt
    assert wall >= sim - core.B * core.dt and wall < sim + 0.5 and overruns == 0
    assert core.blocks == 21
    t = np.concatenate([b.t for _, b in jobs])
    assert np.allclose(np.diff(t), core.dt)


def test_a_stall_is_an_overrun_and_the_pacing_reanchors():
    core, logs = make_core(real_time_factor=1.0)
    core.activate()
    run_blocks(core, 2)
    time.sleep(0.5)                       # the pacing thread was held up
    run_blocks(core, 1)
    assert core.counts['overrun'] == 1 and logs[-1][0] == 'overrun'
    t0 = time.monotonic()
    run_blocks(core, 5)                   # no burst to catch up: paced again
    assert time.monotonic() - t0 >= 4 * core.B * core.dt


def test_lockstep_waits_for_a_control_input_then_times_out():
    core, logs = make_core(real_time_factor=0.0, lockstep=True, lockstep_timeout=0.2)
    core.activate()
    assert len(run_blocks(core, 1)) == 1  # the first block goes without
    with core.cv:
        core.control_force(2.0)           # a held value for block 2
    (job, _), = run_blocks(core, 1)
    assert not job.timed_out and np.all(job.u == 2.0)
    t0 = time.monotonic()
    (job, _), = run_blocks(core, 1)       # nothing came: waits lockstep_timeout
    assert job.timed_out and time.monotonic() - t0 >= 0.2
    assert core.counts['lockstep_timeout'] == 1


def test_inputs_are_checked_and_floods_counted():
    core, logs = make_core()
    with core.cv:
        assert core.crabbing(float('nan')) is False
        assert core.crabbing(60e-6) is True and core.V == 60e-6
        core.control_force(1e9)
        for _ in range(FLOOD_PER_BLOCK):     # with the absurd one: one too many
            core.control_force(1.0)
        core.rolling_speed(-1.0)
        core.control_block(None, np.full(3, 1e9))
    c = core.counts
    assert (c['crabbing_speed.non_finite'], c['control_force.absurd'], c['control_force.flood'],
            c['rolling_speed.invalid'], c['control_force_block.absurd']) == (1, 1, 1, 1, 1)
    assert core.control.held == 1.0
    level, message, values = core.status('active')
    assert level == 'OK' and message == 'inactive (lifecycle): not streaming'
    keys = [k for k, _ in values]
    assert set(KINDS) <= set(keys) and 'crabbing speed V [m/s]' in keys


def test_a_paused_core_publishes_nothing():
    core, _ = make_core(real_time_factor=0.0)
    core.activate()
    run_blocks(core, 3)
    core.pause()
    n = core.sim.sample
    assert core.plan() is None and core.sim.sample == n
