"""The ``wheel`` node in-process: streaming, inputs, lockstep control, parameters, bad input.

Every test has its own rclpy Context on its own domain (``ros_context`` of
conftest.py, DDS kept on localhost).  The wheel spins on its own executor thread
(as ``rclpy.spin`` does in ``main``), the test's probe node on another, so a
slow callback on one side does not hide what the other does.  Physics is checked
against the core run offline; timing bounds are generous (a loaded 2-core
machine must pass)."""
import os
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from squeal_ros.model.iteration import Simulator
from squeal_ros.model.system import build_model
from squeal_ros.nodes.blocks import make_block
from squeal_ros.nodes.wheel import BLOCK_QOS, KINDS, WheelNode
from squeal_ros.params.paramfile import load_params_file

from conftest import ROOT
from wheel_probe import DT, sample_index

CONFIG = os.path.join(ROOT, 'config')


def assert_contiguous(blocks, block_size=None):
    """Every block starts where the previous ended; times are k Δt exactly."""
    assert blocks, 'no blocks received'
    for i, (_, t, x, _) in enumerate(blocks):
        k0 = sample_index(t)
        assert np.array_equal(t, (k0 + np.arange(len(t))) * DT)
        assert np.all(np.isfinite(x))
        if block_size is not None:
            assert len(t) == block_size
        if i:
            prev = blocks[i - 1][1]
            assert k0 == sample_index(prev) + len(prev), f'gap before block {i}'


def peak(blocks, t_from, t_to=np.inf):
    vals = [np.max(np.abs(x)) for _, t, x, _ in blocks if t[0] >= t_from and t[-1] <= t_to]
    assert vals, f'no blocks in [{t_from}, {t_to}] s'
    return max(vals)


# --------------------------------------------------------------------------- streaming
def test_real_time_stream_is_continuous_at_the_configured_rate(harness):
    wheel, probe = harness(diagnostics_period=0.5)
    assert wheel.block_size == 1667
    probe.wait(lambda: probe.blocks(), 10, 'first block')
    t_first = probe.blocks()[0][0]
    time.sleep(2.2)
    wheel.stop()
    time.sleep(0.2)    # drain
    got = probe.blocks()
    in_window = [b for b in got if b[0] <= t_first + 2.0]
    assert 150 <= len(in_window) <= 250, f'{len(in_window)} blocks of 10 ms in 2 s of wall time'
    assert_contiguous(got, 1667)
    msg = got[-1][3]
    dims = msg.layout.dim
    assert [d.label for d in dims] == ['channel', 'sample']
    assert [d.size for d in dims] == [2, 1667] and [d.stride for d in dims] == [3334, 1667]
    assert msg.layout.data_offset == 0
    # the (3,1) squeal is established within 0.1 s, peak contact velocity ~ V (Fig. 8b)
    assert 0.7 * 50e-6 < peak(got, 0.1) < 1.3 * 50e-6
    # friction_force blocks carry the same times
    with probe.lock:
        f = list(probe.f)
    assert f and all(np.all(np.isfinite(x)) for _, x in f)
    # /clock: the simulation time at the end of each block
    ends = {round((sample_index(t) + len(t)) * DT, 9) for _, t, _, _ in got}
    with probe.lock:
        clocks = list(probe.clock)
    assert len(clocks) > 100 and all(b > a for a, b in zip(clocks, clocks[1:], strict=False))
    assert {round(c, 9) for c in clocks} <= ends and round(clocks[-1], 9) == max(ends)
    st, kv = probe.last_diag()
    assert st is not None and st.name == wheel.get_fully_qualified_name() == '/wheel'
    assert 0.7 < float(kv['real_time_factor achieved']) < 1.3
    for key in ('compute per block mean [ms]', 'compute per block max [ms]', 'overruns',
                'late control samples', 'divergences', 'control state',
                'crabbing speed V [m/s]', 'sim time [s]', *KINDS):
        assert key in kv, key
    assert float(kv['crabbing speed V [m/s]']) == 50e-6


def test_fast_mode_equals_offline_run_bit_for_bit(harness):
    # every block from the first: a history of 2 s of fast-mode blocks (test/wheel_probe.py)
    wheel, probe = harness(autostart=False, real_time_factor=0.0, block_depth=4000)
    probe.wait_matched()
    t0 = time.monotonic()
    wheel.start()
    probe.wait(lambda: len(probe.blocks()) >= 60, 30, '60 blocks')
    wall = time.monotonic() - t0
    sim_time = wheel.sample * DT
    wheel.stop()
    got = probe.blocks()
    starts = [sample_index(t) for _, t, _, _ in got]
    assert starts == [k * len(got[0][1]) for k in range(len(got))]   # from 0, none lost
    offline = Simulator(build_model({}))
    n_total = max(sample_index(t) + len(t) for _, t, _, _ in got)
    ref = offline.advance(n_total)
    with probe.lock:
        forces = {sample_index(t): x for t, x in probe.f}
    for _, t, x, _ in got:
        k = sample_index(t)
        assert np.array_equal(x, ref.velocity[k:k + len(x)]), f'block at sample {k}'
        if k in forces:
            assert np.array_equal(forces[k], ref.friction_force[k:k + len(x)])
    # 'as fast as possible' is well above real time even on a loaded machine
    assert sim_time / wall > 2.0, f'only {sim_time / wall:.2f} x real time'


# --------------------------------------------------------------------------- inputs
def test_crabbing_speed_sets_the_limit_cycle_amplitude_and_zero_stops_it(harness):
    wheel, probe = harness(real_time_factor=2.0)
    probe.wait_matched()

    def run_until(t_sim):
        probe.wait(lambda: probe.blocks() and probe.blocks()[-1][1][-1] > t_sim, 20,
                   f'blocks beyond t = {t_sim} s')

    def change(V):
        probe.pub_V.publish(Float64(data=V))
        probe.wait(lambda: wheel.crabbing_speed == V, 5, f'V = {V}')
        return wheel.sample * DT + 0.02   # applied from the next block at the latest

    run_until(0.3)
    t1 = change(25e-6)
    run_until(t1 + 0.3)
    t2 = change(0.0)
    run_until(t2 + 0.2)
    got = probe.blocks()
    assert_contiguous(got)
    p_full = peak(got, 0.1, t1 - 0.02)
    p_half = peak(got, t1 + 0.1, t2 - 0.02)
    p_zero = peak(got, t2 + 0.1)
    # offline the ratio is 0.36 (stick/slip limit cycle, peak velocity below V)
    assert 0.2 < p_half / p_full < 0.7, (p_full, p_half)
    assert p_zero < 1e-3 * p_full, (p_full, p_zero)


K_FEEDBACK = 15000.0    # N s/m, = gamma: cancels the negative slip slope at the squeal frequency


KON_BLOCK = 30          # first controlled block (the squeal is fully developed after ~10 ms)


N_BLOCKS = 130


def feedback_law(model, block):
    """Delay D and force of the velocity feedback of the lockstep test.

    u(t_s) = -K v(t_s - D Δt), with D the smallest whole number of (3,1) periods
    (7 periods = 180 samples at 6476.7 Hz, phase error 0.005 cycle) that is at
    least one block: the controller then computes the whole of block k+1 from
    blocks <= k, and at the squeal frequency the delayed velocity is in phase with
    the present one, so the force is a viscous damper that cancels the negative
    damping gamma of the slip branch.  (Plain -K v of the previous block, without
    the period-matched delay, has an arbitrary phase and does not damp.)
    """
    f31 = model.modes.frequency_hz[model.modes.labels.index((3, 1))]
    q = 1
    while round(q / (f31 * model.time_step)) < block:
        q += 1
    return round(q / (f31 * model.time_step))


@pytest.mark.parametrize('form', ['2-D timed block', '1-D run'])
def test_lockstep_velocity_feedback_reduces_the_squeal(harness, form):
    params = dict(lockstep=True, real_time_factor=0.0, block_duration=0.001,
                  lockstep_timeout=30.0, control_watchdog=0.0)
    model = build_model({})
    B = round(0.001 / DT)
    D = feedback_law(model, B)
    history = []

    def control(t, v):
        """Answer block k with the control block for block k+1."""
        history.append(np.array(v))
        k = len(history) - 1
        if k + 1 >= N_BLOCKS:
            return
        s0 = (k + 1) * B
        allv = np.concatenate(history[-3:])
        base = k * B + len(history[-1]) - len(allv)
        if k + 1 >= KON_BLOCK:
            u = -K_FEEDBACK * allv[np.arange(s0, s0 + B) - D - base]
        else:
            u = np.zeros(B)
        if form == '1-D run':   # applied from the next unsimulated sample = s0 in lockstep
            msg = Float64MultiArray(data=u.tolist())
            msg.layout.dim = [MultiArrayDimension(label='sample', size=B, stride=B)]
        else:
            msg = make_block((s0 + np.arange(B)) * DT, u)
        probe.pub_blk.publish(msg)

    wheel, probe = harness(autostart=False, on_block=control, **params)
    assert wheel.block_size == B
    probe.wait_matched()
    wheel.start()
    probe.wait(lambda: len(probe.blocks()) >= N_BLOCKS, 60, f'{N_BLOCKS} lockstep blocks')
    got = probe.blocks()[:N_BLOCKS]
    assert_contiguous(got, B)
    v = np.concatenate([x for _, _, x, _ in got])
    per_block = np.abs(v).reshape(N_BLOCKS, B).max(axis=1)
    before = per_block[KON_BLOCK - 10:KON_BLOCK].max()
    after = per_block[-10:].max()
    assert before > 0.7 * 50e-6          # squealing before the loop closes
    reduction_db = 20 * np.log10(before / after)
    assert reduction_db >= 10.0, f'only {reduction_db:.1f} dB'
    counts = wheel.counts()
    assert counts['lockstep_timeout'] == 0 and counts['control_force_block.late'] == 0
    # lockstep is deterministic: the same closed loop offline gives the same stream
    sim = Simulator(model)
    ref = []
    for k in range(N_BLOCKS):
        s0 = k * B
        if k >= KON_BLOCK:
            allv = np.concatenate(ref)
            u = -K_FEEDBACK * allv[np.arange(s0, s0 + B) - D]
        else:
            u = 0.0
        ref.append(sim.advance(B, control_force=u).velocity)
    assert np.array_equal(v, np.concatenate(ref))


def test_lockstep_without_controller_advances_on_timeout_and_counts_late_blocks(harness):
    wheel, probe = harness(autostart=False, lockstep=True, real_time_factor=0.0,
                           lockstep_timeout=0.2, diagnostics_period=0.1)
    probe.wait_matched()
    wheel.start()
    time.sleep(1.3)
    n = wheel.counts()['lockstep_timeout']
    assert 2 <= n <= 8, n                    # ~6 timeouts of 0.2 s in 1.3 s
    assert len(probe.blocks()) <= n + 2      # nothing runs ahead of the gate
    _, kv = probe.last_diag()
    assert 'lockstep' in kv['control state']
    # a controller answering too late: its block is for samples already simulated
    probe.pub_blk.publish(make_block(np.arange(10) * DT, np.zeros(10)))
    probe.wait(lambda: wheel.counts()['control_force_block.late'] == 1, 5, 'late block')
    assert_contiguous(probe.blocks())


# --------------------------------------------------------------------------- parameters
def test_parameters_through_a_parameter_client(harness):
    wheel, probe = harness(real_time_factor=2.0)
    client = AsyncParameterClient(probe.node, 'wheel')
    assert client.wait_for_services(timeout_sec=10.0)
    probe.wait_matched()

    def call(params, atomic=False):
        fut = (client.set_parameters_atomically if atomic else client.set_parameters)(params)
        probe.wait(fut.done, 15, 'parameter service')
        return fut.result().results if not atomic else [fut.result().result]

    def get(name):
        fut = client.get_parameters([name])
        probe.wait(fut.done, 10, 'get_parameters')
        return parameter_value_to_python(fut.result().values[0])

    probe.wait(lambda: probe.blocks() and probe.blocks()[-1][1][-1] > 0.15, 20, 'squeal')
    # refused: each leaves the parameter and the simulation as they were
    bad = [('disc.thickness', -0.001), ('disc.inner_radius', 0.05), ('friction.law', 'magic'),
           ('friction.gamma', float('nan')), ('time_step', 1e-3), ('time_step', 1e-6),
           ('modes.loss_factor', [0.1, 0.2]), ('crabbing_speed', -1.0)]
    model_before = wheel.model
    for name, value in bad:
        before = get(name)
        (res,) = call([Parameter(name, value=value)])
        assert not res.successful, name
        assert name in res.reason and '\n' not in res.reason, res.reason
        assert get(name) == before, name
    assert wheel.model is model_before
    assert wheel.crabbing_speed == 50e-6
    # a mode list that does not pair up, atomically
    (res,) = call([Parameter('modes.m', value=[3]), Parameter('modes.n', value=[1, 1])],
                  atomic=True)
    assert not res.successful and 'modes' in res.reason

    # accepted: an integer for a double parameter is converted; gamma 1000 stops the squeal
    t_ok = probe.blocks()[-1][1][-1]
    p_before = peak(probe.blocks(), 0.1)
    (res,) = call([Parameter('friction.gamma', value=1000)])
    assert res.successful, res.reason
    assert get('friction.gamma') == 1000.0
    probe.wait(lambda: wheel.model.params['friction.gamma'] == 1000.0, 5, 'model swap')
    t_change = wheel.sample * DT + 0.02
    probe.wait(lambda: probe.blocks()[-1][1][-1] > t_change + 0.15, 20, 'decay')
    assert peak(probe.blocks(), t_change + 0.1) < 1e-2 * p_before
    assert t_change > t_ok
    (res,) = call([Parameter('friction.gamma', value=15000.0)])
    assert res.successful

    # a new disc rebuilds the modes in the parameter callback while the stream flows
    f_before = wheel.model.modes.frequency_hz.copy()
    n0 = len(probe.blocks())
    t_req = time.monotonic()
    (res,) = call([Parameter('disc.thickness', value=0.00313)])
    n_during = len([b for b in probe.blocks()[n0:] if b[0] > t_req])
    assert res.successful, res.reason
    probe.wait(lambda: wheel.model.params['disc.thickness'] == 0.00313, 5, 'disc swap')
    assert np.all(wheel.model.modes.frequency_hz > f_before)   # thicker disc, stiffer
    assert n_during >= 2, f'{n_during} blocks arrived while the modes were rebuilt'
    # the modal table: one mode, atomically (m, n and loss factor together)
    (res,) = call([Parameter('modes.m', value=[3]), Parameter('modes.n', value=[1]),
                   Parameter('modes.loss_factor', value=[0.004])], atomic=True)
    assert res.successful, res.reason
    probe.wait(lambda: wheel.model.modes.labels == [(3, 1)], 5, 'mode table swap')
    n_now = len(probe.blocks())
    probe.wait(lambda: len(probe.blocks()) > n_now + 10, 10, 'stream after the swap')
    # through all of it: one continuous stream, finite, with V unchanged
    assert_contiguous(probe.blocks())
    assert wheel.crabbing_speed == 50e-6


@pytest.mark.parametrize('name, mode', [('fig8a.yaml', (2, 1)), ('wheel.yaml', (3, 1))])
def test_params_file_loads_and_sets_the_squeal_mode(harness, name, mode):
    path = os.path.join(CONFIG, name)
    wheel, probe = harness(autostart=False, cli_args=['--ros-args', '--params-file', path],
                           real_time_factor=0.0, block_duration=0.05)
    file_values = load_params_file(path)
    assert list(wheel.get_parameter('modes.loss_factor').value) == \
        file_values['modes.loss_factor']
    assert wheel.get_parameter('friction.law').value == file_values['friction.law']
    assert wheel.get_parameter('real_time_factor').value == 0.0   # override beats file
    probe.wait_matched()
    wheel.start()
    probe.wait(lambda: probe.blocks() and probe.blocks()[-1][1][0] > 0.15, 30, 'blocks')
    _, t, v, _ = probe.blocks()[-1]
    spec = np.abs(np.fft.rfft(v * np.hanning(v.size)))
    f_peak = np.fft.rfftfreq(v.size, DT)[np.argmax(spec)]
    f_mode = wheel.model.modes.frequency_hz[wheel.model.modes.labels.index(mode)]
    assert abs(f_peak - f_mode) < 0.02 * f_mode, (f_peak, f_mode)


def test_namespace_remap_keeps_clock_and_diagnostics_global(ros_context):
    wheel = WheelNode(context=ros_context, autostart=False,
                      cli_args=['--ros-args', '-r', '__ns:=/bogie1/wheel_l'])
    try:
        assert wheel._pub_v.topic_name == '/bogie1/wheel_l/contact_velocity'
        assert wheel._pub_f.topic_name == '/bogie1/wheel_l/friction_force'
        assert wheel._pub_clock.topic_name == '/clock'
        assert wheel._pub_diag.topic_name == '/diagnostics'
        assert wheel.get_fully_qualified_name() == '/bogie1/wheel_l/wheel'
        desc = wheel.describe_parameter('time_step')
        assert desc.read_only and 's' in desc.description and '(0, 0.01]' in desc.description
        desc = wheel.describe_parameter('observers.radius')
        assert desc.type == Parameter.Type.DOUBLE_ARRAY.value and not desc.dynamic_typing
        assert wheel.describe_parameter('crabbing_speed').floating_point_range[0].to_value == 10
    finally:
        wheel.destroy_node()


# --------------------------------------------------------------------------- bad input
def malformed_blocks():
    m = Float64MultiArray()
    m.layout.dim = [MultiArrayDimension(label='channel', size=2, stride=20),
                    MultiArrayDimension(label='sample', size=10, stride=10)]
    m.data = [0.0] * 5                                     # 2 x 10 declared, 5 given
    three = Float64MultiArray()
    three.layout.dim = [MultiArrayDimension(size=1)] * 3
    three.data = [0.0]
    empty = Float64MultiArray()
    return [m, three, empty]


def test_bad_input_is_refused_counted_and_the_stream_stays_finite(harness):
    wheel, probe = harness(control_watchdog=0.3, diagnostics_period=0.2)
    pub_U = probe.node.create_publisher(Float64, 'rolling_speed', BLOCK_QOS)
    probe.wait_matched()
    probe.wait(lambda: pub_U.get_subscription_count() >= 1, 10, 'rolling_speed discovery')
    probe.wait(lambda: probe.blocks(), 10, 'first block')
    for V in (float('nan'), float('inf'), -1e-5, 20.0):
        probe.pub_V.publish(Float64(data=V))
    for U in (float('nan'), -1.0, 0.0):
        pub_U.publish(Float64(data=U))
    for u in (float('nan'), 1e9):
        probe.pub_u.publish(Float64(data=u))
    for msg in malformed_blocks():
        probe.pub_blk.publish(msg)
    now = wheel.sample * DT
    probe.pub_blk.publish(make_block(np.array([now + 1.0, now + 0.5]), np.zeros(2)))  # order
    probe.pub_blk.publish(Float64MultiArray(data=[0.0, float('nan')]))                # NaN run
    probe.pub_blk.publish(make_block(now + 0.05 + np.arange(3) * DT, np.full(3, 5e3)))  # absurd
    probe.pub_blk.publish(make_block(np.arange(3) * DT, np.zeros(3)))                 # late
    probe.pub_blk.publish(make_block(1e6 + np.arange(3) * DT, np.zeros(3)))           # horizon
    expected = [k for k in KINDS if k not in ('crabbing_speed.flood', 'control_force_block.flood',
                                              'lockstep_timeout', 'overrun', 'divergence',
                                              'internal_error')]

    def missing(kinds):
        return {k: v for k, v in wheel.counts().items() if k in kinds and not v}

    first = [k for k in expected if k not in ('control_force.flood', 'watchdog_timeout')]
    probe.wait(lambda: not missing(first), 10, lambda: f'every kind counted: {missing(first)}')
    # a flood (after the above: the input history keeps only the newest 100 messages);
    # its held 0.5 N goes back to 0 by the watchdog when the messages stop
    end = time.monotonic() + 10
    while not wheel.counts()['control_force.flood'] and time.monotonic() < end:
        for _ in range(200):
            probe.pub_u.publish(Float64(data=0.5))
        time.sleep(0.005)
    probe.wait(lambda: not missing(expected), 10,
               lambda: f'flood and watchdog: {missing(expected)}')
    assert not missing(expected), missing(expected)
    n_now = len(probe.blocks())
    probe.wait(lambda: len(probe.blocks()) > n_now + 30, 10, 'stream after bad input')
    time.sleep(0.5)
    st, kv = probe.last_diag()
    for k in expected:
        assert int(kv[k]) >= 1, k
    assert kv['control state'].startswith('watchdog')
    assert float(kv['control force held [N]']) == 0.0
    assert wheel.crabbing_speed == 50e-6
    assert_contiguous(probe.blocks())
    assert wheel.counts()['internal_error'] == 0


def test_linear_law_blow_up_is_reset_not_streamed(harness):
    path = os.path.join(CONFIG, 'fig7b.yaml')
    wheel, probe = harness(autostart=False, cli_args=['--ros-args', '--params-file', path],
                           real_time_factor=0.0, diagnostics_period=0.1)
    assert wheel.model.friction.name == 'linear'
    probe.wait_matched()
    wheel.start()
    probe.wait(lambda: wheel.counts()['divergence'] >= 3, 30, 'three divergences')
    probe.wait(lambda: int(probe.last_diag()[1].get('divergences', 0)) >= 3, 10, 'diagnostics')
    wheel.stop()
    got = probe.blocks()
    assert got and all(np.all(np.isfinite(x)) for _, _, x, _ in got)
    assert max(np.max(np.abs(x)) for _, _, x, _ in got) <= wheel.model.velocity_limit
    # the stream is the core's 'reset' run: deterministic, finite, growing again after each reset
    ref = Simulator(wheel.model).advance(max(sample_index(t) + len(t) for _, t, _, _ in got))
    for _, t, x, _ in got:
        k = sample_index(t)
        assert np.array_equal(x, ref.velocity[k:k + len(x)])
    assert ref.divergences[:1] == [4473]


def test_stop_policy_halts_and_a_parameter_change_resumes(harness):
    path = os.path.join(CONFIG, 'fig7b.yaml')
    wheel, probe = harness(cli_args=['--ros-args', '--params-file', path],
                           real_time_factor=0.0, divergence_policy='stop',
                           diagnostics_period=0.1)
    probe.wait(lambda: wheel.halted, 30, 'halt')
    stopped_at = wheel.sample
    assert stopped_at == 4473                    # the first divergence of fig 7(b)
    probe.wait(lambda: probe.last_diag()[0] is not None
               and probe.last_diag()[0].level == DiagnosticStatus.ERROR, 10, 'diagnostics ERROR')
    time.sleep(0.3)
    assert wheel.sample == stopped_at
    res = wheel.set_parameters([Parameter('divergence_policy', value='reset')])[0]
    assert res.successful
    probe.wait(lambda: wheel.sample > stopped_at + 10000, 10, 'resumed')
    assert not wheel.halted
    got = probe.blocks()
    assert all(np.all(np.isfinite(x)) for _, _, x, _ in got)
